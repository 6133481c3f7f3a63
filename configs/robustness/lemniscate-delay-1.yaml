# docs/robustness.md: the lemniscate of the paper behind a real sensor (the pose one sample late).
name: lemniscate-delay-1
duration_s: 50
sensor:
  delay_samples: 1
