# The default study (docs/study.md): the paper's two cases and the conditions of a real robot,
# for every controller, over five seeds. `anpc study` runs it; `--seeds 1-20` for more.
name: robustness
base: ../lemniscate.yaml
seeds: 1-5
# anpc adapts online behind its dead zone (the default); anpc-offline keeps its offline weights.
controllers: [anpc, anpc-offline, anpc-nominal, kanayama, linear-mpc]
variations:
  - name: paper-lemniscate
  - name: paper-square
    base: ../square.yaml
  # Pose noise of a real sensor (docs/robustness.md).
  - name: noise-1cm
    scenario: {sensor: {noise_std_position_m: 0.01, noise_std_heading_rad: 0.02}}
  - name: noise-2cm
    scenario: {sensor: {noise_std_position_m: 0.02, noise_std_heading_rad: 0.04}}
  # The pose one sample late, alone and with noise.
  - name: delay-1
    scenario: {sensor: {delay_samples: 1}}
  - name: delay-1-noise-1cm
    scenario: {sensor: {delay_samples: 1, noise_std_position_m: 0.01, noise_std_heading_rad: 0.02}}
  # Each wheel's torque saturated at 0.02 N m: the predictive controller and Kanayama lose the
  # robot in most seeds (docs/control.md's start table has the single runs).
  - name: torque-limit-0.02
    scenario: {torque_limits: {right_Nm: 0.02, left_Nm: 0.02}}
  - name: torque-limit-0.03
    scenario: {torque_limits: {right_Nm: 0.03, left_Nm: 0.03}}
  # Three poses in ten lost.
  - name: dropout-30pct
    scenario: {sensor: {dropout_probability: 0.3}}
  # A payload: the mass doubles at 20 s.
  - name: payload-step
    scenario: {events: [{time_s: 20, mass_kg: 1.3}]}
  # A heavier payload: the mass triples at 15 s.
  - name: payload-x3
    scenario: {events: [{time_s: 15, mass_kg: 1.95}]}
  # A robot that differs from the catalogue the controllers know (configs/mismatch.yaml says
  # why these values): each alone, then all together.
  - name: friction
    scenario: {plant: {viscous_friction_Nms: [0.0001, 0.0001], coulomb_friction_Nm: [0.001, 0.001]}}
  - name: actuator-lag
    scenario: {plant: {actuator_time_constant_s: 0.05}}
  - name: wheel-radius-2pct
    scenario: {plant: {wheel_radius_right_m: 0.03366}}
  - name: mismatch-all
    scenario: ../mismatch.yaml
  # A start 0.5 m in front of the reference's first pose, 45 degrees off its heading.
  - name: initial-offset
    scenario: ../start/lemniscate-ahead-plus45.yaml
  # A start 1 m behind the reference's first pose, facing away (no loss bound).
  - name: start-far-backwards
    scenario: ../start/lemniscate-far-backwards.yaml
