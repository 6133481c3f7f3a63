# The paper's square (1 m side at 0.05 m/s, from (0, -0.1, 0), one 80 s lap, its disturbance) on
# the paper's robot in MuJoCo (docs/mujoco.md).
name: mujoco-square
trajectory: square
disturbance: paper
plant:
  engine: mujoco
  model: ../robots/paper.xml
