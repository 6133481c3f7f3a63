# The paper's lemniscate (eqs. 77-79, from (0.75, -0.25, pi/2), 50 s, its disturbance) on the
# paper's robot in MuJoCo: wheel-ground contact, wheel inertia and a caster (docs/mujoco.md).
name: mujoco-lemniscate
trajectory: lemniscate
duration_s: 50
disturbance: paper
plant:
  engine: mujoco
  model: ../robots/paper.xml
