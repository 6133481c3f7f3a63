# The paper's lemniscate (configs/lemniscate.yaml) on a robot that differs from the catalogue
# the controllers know (docs/scenarios.md, `plant`): friction at each wheel, a motor lag and a
# right wheel 2 % larger than the left. For the 0.65 kg robot on 33 mm wheels:
# - Coulomb 0.001 N m per wheel is a rolling resistance of 2 c / r = 0.061 N, 0.0095 of its
#   weight, that of hard wheels on a hard floor;
# - viscous 0.0001 N m s/rad per wheel, the gearbox's losses of a torque-controlled motor (the
#   back-EMF is the current loop's to cancel): 0.00058 N m at the lemniscate's typical 0.19 m/s
#   (5.8 rad/s at the wheel), 7 % of its typical wheel torque; alone it slows a coasting robot
#   with the time constant M r^2 / (2 b) = 3.5 s;
# - 0.05 s, a small geared DC motor's current and speed loop;
# - 0.66 mm more radius on the right: a worn or under-inflated tyre, or a calibration error.
# The controllers still believe the catalogue robot (no controller.nominal_model).
name: mismatch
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
  viscous_friction_Nms: [0.0001, 0.0001]
  coulomb_friction_Nm: [0.001, 0.001]
  actuator_time_constant_s: 0.05
  wheel_radius_right_m: 0.03366
disturbance: paper
