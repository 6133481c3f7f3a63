# A scenario that sets every key of docs/scenarios.md, none at its default: the round trip
# through scenario.yaml (tests/cli/scenario_round_trip_test.cpp) must keep each.
name: every-key
sample_time_s: 0.4
duration_s: 12
transient_s: 4
lost_position_error_m: 2.5
seed: 7
trajectory: {kind: circle, center_x_m: 0.1, center_y_m: -0.2, radius_m: 0.9, period_s: 70, phase_rad: -1.2}
initial_pose: [0.1, -1.15, 0.3]
plant:
  mass_kg: 0.7
  inertia_kgm2: 0.34
  axle_length_m: 0.11
  wheel_radius_m: 0.034
  panels_per_sample: 3
  viscous_friction_Nms: [0.0004, 0.0005]
  coulomb_friction_Nm: [0.0008, 0.001]
  actuator_time_constant_s: 0.04
  wheel_radius_right_m: 0.0345
  wheel_radius_left_m: 0.0338
  rk4_steps_per_panel: 64
disturbance:
  linear:
    - {kind: sine, amplitude: 0.005, frequency_radps: 1.5, phase_rad: 0.2}
    - {kind: step, amplitude: -0.002, start_s: 6}
  angular:
    - {kind: constant, amplitude: 0.003}
torque_limits: {right_Nm: 0.3, left_Nm: 0.28}
sensor:
  noise_std_position_m: 0.002
  noise_std_heading_rad: 0.004
  delay_samples: 1
  dropout_probability: 0.05
  encoders: {noise_std_radps: 0.05, counts_per_revolution: 512}
estimator:
  kind: ekf
  use_encoders: false
  process_linear_acceleration_std_mps2: 0.002
  process_angular_acceleration_std_radps2: 0.003
  process_position_std_m: 3.0e-5
  process_heading_std_rad: 4.0e-5
  initial_position_std_m: 0.02
  initial_heading_std_rad: 0.03
events:
  - {time_s: 5, mass_kg: 0.9}
  - {time_s: 8, inertia_kgm2: 0.4, axle_length_m: 0.12, wheel_radius_m: 0.035}
excitation: {sample_time_s: 0.4, amplitude_Nm: [0.0004, 0.0006], offset_Nm: [0.0001, -0.0001], switch_probability: 0.4, min_hold_samples: 2}
controller:
  kind: anpc
  predictor: nominal
  feedforward: model-inverse
  horizon: 4
  tail_s: 0.5
  optimizer: gradient
  q: 50
  q_theta: 2
  r: 0.2
  r_rate: 0.5
  q_v: 20
  q_omega: 0.1
  max_speed_mps: 0.4
  max_reverse_speed_mps: 0.05
  max_angular_speed_radps: 3
  motion_limit_weight: 5000
  max_iterations: 15
  tolerance: 1.0e-8
  paper_learning_rate: 0.5
  apply: first
  time_budget_us: 0
  warm_start: false
  adapt: false
  adapt_forgetting: 0.95
  adapt_initial_covariance: 0.2
  adapt_dead_zone_m: 0.004
  adapt_gate_window_s: 1.5
  adapt_hold_at_limits: false
  adapt_hold_error_m: 0.2
  adapt_change_after_s: 3
  adapt_change_covariance: 0.05
  adapt_feedforward: false
  kanayama: {k_x_per_s: 0.6, k_y_per_m2: 30, k_theta_per_m: 7, velocity_loop_gain: 0.9}
  nominal_model: {mass_kg: 0.66, inertia_kgm2: 0.35, axle_length_m: 0.104, wheel_radius_m: 0.0332}
  linear_mpc: {model: kinematic, horizon: 8, pose_weight: [2, 2, 0.05], velocity_weight: [0.1, 0.2], input_weight: [0.5, 0.6], velocity_loop_gain: 0.8}
