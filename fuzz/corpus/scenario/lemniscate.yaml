# The paper's first case study (section IV): lemniscate of eqs. 77-78 for one lap of 50 s,
# from the initial posture (0.75, -0.25, pi/2), with the disturbance 0.01 sin(2t) on both
# accelerations, sampled at Ts = 0.5 s. Every key: docs/scenarios.md.
name: lemniscate
sample_time_s: 0.5
duration_s: 50
transient_s: 10
seed: 1
trajectory:
  kind: lemniscate
  center_x_m: 0.75
  center_y_m: 0.0
  amplitude_x_m: 0.75
  amplitude_y_m: 1.0
  period_s: 50
initial_pose: [0.75, -0.25, 1.5707963267948966]
plant:
  mass_kg: 0.65
  inertia_kgm2: 0.36
  axle_length_m: 0.105
  wheel_radius_m: 0.033
disturbance: paper
