# The paper's lemniscate with each wheel's torque saturated at 0.005 N m: the robot may not be
# able to follow; the run then ends with exit code 3 and its reason (docs/control.md).
name: lemniscate-torque-0.005
trajectory: lemniscate
torque_limits: {right_Nm: 0.005, left_Nm: 0.005}
