# The identifier's online adaptation (recursive least squares on its output layer) and what gates
# it: without a gate, behind the default dead zone (3 mm, or the sensor's position noise when
# larger), and with smaller and larger zones; where it helps (friction, a payload) and where it
# must cost nothing (the paper's cases, pose noise, delay). docs/study.md has the table.
name: adaptation
base: ../lemniscate.yaml
seeds: 1-5
controllers:
  - anpc-offline
  - {name: no-gate, like: anpc-adaptive, controller: {adapt_dead_zone_m: 0}}
  - {name: zone-2mm, like: anpc-adaptive, controller: {adapt_dead_zone_m: 0.002}}
  - anpc
  - {name: zone-6mm, like: anpc-adaptive, controller: {adapt_dead_zone_m: 0.006}}
  - {name: p0-1e-4, like: anpc-adaptive, controller: {adapt_dead_zone_m: 0, adapt_initial_covariance: 0.0001}}
  # What it learns from: anpc without its holds (at the limits, 5 cm off the reference), and
  # with the change detector (P0 = 1e-3, set to 0.1 after 2 s of an open gate).
  - {name: no-hold, like: anpc, controller: {adapt_hold_at_limits: false, adapt_hold_error_m: .inf}}
  - {name: change-2s, like: anpc, controller: {adapt_initial_covariance: 0.001, adapt_change_after_s: 2}}
variations:
  - name: paper-lemniscate
  - name: paper-square
    base: ../square.yaml
  - name: noise-1cm
    scenario: {sensor: {noise_std_position_m: 0.01, noise_std_heading_rad: 0.02}}
  - name: noise-2cm
    scenario: {sensor: {noise_std_position_m: 0.02, noise_std_heading_rad: 0.04}}
  - name: delay-1
    scenario: {sensor: {delay_samples: 1}}
  - name: friction
    scenario: {plant: {viscous_friction_Nms: [0.0001, 0.0001], coulomb_friction_Nm: [0.001, 0.001]}}
  - name: payload-step
    scenario: {events: [{time_s: 20, mass_kg: 1.3}]}
  - name: dropout-30pct
    scenario: {sensor: {dropout_probability: 0.3}}
  - name: payload-x3
    scenario: {events: [{time_s: 15, mass_kg: 1.95}]}
  - name: start-far-backwards
    scenario: ../start/lemniscate-far-backwards.yaml
