# docs/robustness.md: the square of the paper behind a real sensor (the pose one sample late).
name: square-delay-1
duration_s: 80
trajectory:
  kind: square
sensor:
  delay_samples: 1
