controller:
  period_s: 0.002
  gain_ramp_s: 600
  estimator: {period_s: 0.002, initial_xy_m: [-0.0, 4.9e-324], initial_yaw_rad: 1e308, initial_heading_foot: right}
runner:
  csv_path: "tab\there \"quoted\" back\\slash \x7f \u00e9 /tmp/x.csv"
  candump_path: ''
