# The paper's lemniscate from a start 0.5 m in front of the reference's first pose, the heading
# +45 degrees off it, at rest (docs/control.md, "A start a robot can take").
name: lemniscate-ahead-plus45
trajectory: lemniscate
initial_pose: [0.925562, 0.468165, 1.997424]
