# docs/robustness.md: the square of the paper behind a real sensor (pose noise 0.01 m / 0.02 rad and wheel encoders).
name: square-noise-1cm-encoders
duration_s: 80
trajectory:
  kind: square
sensor:
  noise_std_position_m: 0.01
  noise_std_heading_rad: 0.02
  encoders:
    noise_std_radps: 0.05
    counts_per_revolution: 512
