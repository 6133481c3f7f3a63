name: fuzz-seed
sample_time_s: 0.5
duration_s: 20
transient_s: 2
lost_position_error_m: 1.5
seed: 42
trajectory: {kind: circle, center_x_m: 0, center_y_m: 0, radius_m: 1, period_s: 40, phase_rad: 0.1}
initial_pose: [1.0, -0.1, 1.5]
plant: {mass_kg: 1.2, inertia_kgm2: 0.003, axle_length_m: 0.2, wheel_radius_m: 0.03, panels_per_sample: 4}
disturbance:
  linear:
    - {kind: sine, amplitude: 0.01, frequency_radps: 2}
    - {kind: step, amplitude: -0.02, start_s: 20}
  angular:
    - {kind: constant, amplitude: 0.005}
torque_limits: {right_Nm: 0.05, left_Nm: 0.05}
sensor:
  noise_std_position_m: 0.01
  delay_samples: 1
  dropout_probability: 0.1
  encoders: {noise_std_radps: 0.01, counts_per_revolution: 512}
estimator: {kind: ekf, use_encoders: true, initial_position_std_m: 0.02}
events:
  - {time_s: 25, mass_kg: 1.3}
excitation: {sample_time_s: 0.5, amplitude_Nm: [0.0005, 0.0005], offset_Nm: [0, 0], switch_probability: 0.5, min_hold_samples: 1}
controller:
  kind: anpc
  predictor: nominal
  feedforward: model-inverse
  horizon: 5
  optimizer: gauss-newton
  q: 100
  max_speed_mps: .inf
  apply: first
  adapt: true
  kanayama: {k_x_per_s: 1, velocity_loop_gain: 0.5}
  linear_mpc: {model: kinematic, horizon: 10, pose_weight: [1, 1, 0.1], input_weight: [1, 1]}
