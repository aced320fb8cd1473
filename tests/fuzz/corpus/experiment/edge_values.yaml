experiment:
  one_foot_at_s: 0
  rate_hz: 100
  push: {after_one_foot_s: 1e308, impulse_Ns: 0, duration_s: 1e-300, direction: [1e-9, 1e-9], link: l_sole, point_m: [0, 0, 1e308]}
  placement_model: lip
  step_time_s: 2
  trigger_angular_momentum_gain: 1e308
  gain_ramp_s: 0
  settle_s: 3
  max_duration_s: 1e308
controller:
  period_s: 0.01
  step: {enabled: true}
