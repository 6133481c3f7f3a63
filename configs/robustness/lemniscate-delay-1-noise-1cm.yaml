# docs/robustness.md: the lemniscate of the paper behind a real sensor (the pose one sample late, noise 0.01 m / 0.02 rad).
name: lemniscate-delay-1-noise-1cm
duration_s: 50
sensor:
  delay_samples: 1
  noise_std_position_m: 0.01
  noise_std_heading_rad: 0.02
