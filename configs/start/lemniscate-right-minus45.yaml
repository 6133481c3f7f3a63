# The paper's lemniscate from a start 0.5 m to the right of the reference's first pose, the heading
# -45 degrees off it, at rest (docs/control.md, "A start a robot can take").
name: lemniscate-right-minus45
trajectory: lemniscate
initial_pose: [1.218165, -0.175562, 0.426627]
