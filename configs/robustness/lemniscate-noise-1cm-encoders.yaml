# docs/robustness.md: the lemniscate of the paper behind a real sensor (pose noise 0.01 m / 0.02 rad and wheel encoders).
name: lemniscate-noise-1cm-encoders
duration_s: 50
sensor:
  noise_std_position_m: 0.01
  noise_std_heading_rad: 0.02
  encoders:
    noise_std_radps: 0.05
    counts_per_revolution: 512
