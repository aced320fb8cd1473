duration_s: 1e-300
sim: {period_s: 1e-9, substeps: 1000000000, gravity: no, contact_enabled: off}
initial: {joints_deg: {l_knee: -124, r_knee: -0.0}, standing: false, base_position_m: [0, 0, 1e308], base_rpy_deg: [1e308, -1e308, 0]}
posture_hold: {kp_Nmprad: 1e308, gravity_compensation: frozen}
sensors: {seed: 18446744073709551615, encoder_rad: {noise_std: 1e308, quantum: 4.9e-324}}
mismatch: {all: {mass_scale: 1e-308}, bodies: {chest: {inertia_scale: 1e308}}}
fall: {min_base_height_m: -1e308, max_tilt_deg: 180, touch_margin_m: 0}
