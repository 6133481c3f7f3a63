# docs/robustness.md: the lemniscate of the paper behind a real sensor (the pose two samples late).
name: lemniscate-delay-2
duration_s: 50
sensor:
  delay_samples: 2
