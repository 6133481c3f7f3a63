# The paper's lemniscate from a start 0.5 m behind the reference's first pose, the heading
# +45 degrees off it, at rest (docs/control.md, "A start a robot can take").
name: lemniscate-behind-plus45
trajectory: lemniscate
initial_pose: [0.574438, -0.468165, 1.997424]
