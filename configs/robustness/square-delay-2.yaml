# docs/robustness.md: the square of the paper behind a real sensor (the pose two samples late).
name: square-delay-2
duration_s: 80
trajectory:
  kind: square
sensor:
  delay_samples: 2
