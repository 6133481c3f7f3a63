# docs/robustness.md: the lemniscate of the paper behind a real sensor (pose noise 0.02 m / 0.04 rad).
name: lemniscate-noise-2cm
duration_s: 50
sensor:
  noise_std_position_m: 0.02
  noise_std_heading_rad: 0.04
