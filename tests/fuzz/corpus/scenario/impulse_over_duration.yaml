pushes:
  - {direction: [0, 1, 0], impulse_Ns: 1e308, start_s: 0, duration_s: 1e-10}
