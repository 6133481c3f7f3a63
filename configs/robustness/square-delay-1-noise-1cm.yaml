# docs/robustness.md: the square of the paper behind a real sensor (the pose one sample late, noise 0.01 m / 0.02 rad).
name: square-delay-1-noise-1cm
duration_s: 80
trajectory:
  kind: square
sensor:
  delay_samples: 1
  noise_std_position_m: 0.01
  noise_std_heading_rad: 0.02
