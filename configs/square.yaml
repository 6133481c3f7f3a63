# The paper's second case study (section IV): a 1 m square at 0.05 m/s, one lap of 80 s, from
# (0, -0.1, 0), with the disturbance 0.01 sin(2t) on both accelerations, Ts = 0.5 s. The paper
# gives no size or speed: these are the code's choices (docs/paper-notes.md sec. 2). Every key:
# docs/scenarios.md.
name: square
sample_time_s: 0.5
duration_s: 80
transient_s: 10
seed: 1
trajectory:
  kind: square
  origin_x_m: 0.0
  origin_y_m: 0.0
  side_m: 1.0
  speed_mps: 0.05
initial_pose: [0.0, -0.1, 0.0]
disturbance: paper
