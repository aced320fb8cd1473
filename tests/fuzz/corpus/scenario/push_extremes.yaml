pushes:
  - {link: l_sole, point_m: [1e308, 0, 0], direction: [1e-150, 0, 0], force_N: 1e308, start_s: 1e308, duration_s: 1e308}
  - {link: chest, direction: [1e150, -1e150, 1e150], force_N: 1, start_s: 0}
