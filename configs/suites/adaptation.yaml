# How much the identifier's online adaptation (recursive least squares on its output layer)
# should trust the offline weights: the initial covariance P0 and the forgetting factor, where
# it helps (friction, a payload) and where it hurts (pose noise). docs/study.md has the table.
name: adaptation
base: ../lemniscate.yaml
seeds: 1-5
controllers:
  - anpc
  - anpc-adaptive
  - {name: adapt-p0-0.01, like: anpc-adaptive, controller: {adapt_initial_covariance: 0.01}}
  - {name: adapt-p0-1e-4, like: anpc-adaptive, controller: {adapt_initial_covariance: 0.0001}}
  - {name: adapt-f-0.999, like: anpc-adaptive, controller: {adapt_forgetting: 0.999}}
variations:
  - name: paper-lemniscate
  - name: noise-1cm
    scenario: {sensor: {noise_std_position_m: 0.01, noise_std_heading_rad: 0.02}}
  - name: friction
    scenario: {plant: {viscous_friction_Nms: [0.0001, 0.0001], coulomb_friction_Nm: [0.001, 0.001]}}
  - name: payload-step
    scenario: {events: [{time_s: 20, mass_kg: 1.3}]}
