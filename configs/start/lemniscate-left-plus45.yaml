# The paper's lemniscate from a start 0.5 m to the left of the reference's first pose, the heading
# +45 degrees off it, at rest (docs/control.md, "A start a robot can take").
name: lemniscate-left-plus45
trajectory: lemniscate
initial_pose: [0.281835, 0.175562, 1.997424]
