# The paper's lemniscate from a start 1 m behind the reference's first pose, facing away from it
# (its heading + pi), at rest, with no loss bound: the controller has to turn round and catch up
# (docs/study.md, "What the adaptation learns from").
name: lemniscate-far-backwards
trajectory: lemniscate
initial_pose: [0.398877, -0.936329, -1.929567]
lost_position_error_m: .inf
