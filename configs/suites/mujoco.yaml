# The controllers on robots in the MuJoCo physics engine (docs/mujoco.md): the paper's robot and
# the variants a user meets, each on the paper's two cases, over five seeds. `anpc study --suite
# configs/suites/mujoco.yaml` runs it; `--seeds 1-20` for more.
name: mujoco
base: ../mujoco/lemniscate.yaml
seeds: 1-5
controllers: [anpc, anpc-offline, anpc-nominal, kanayama, linear-mpc]
variations:
  - name: paper-lemniscate
  - name: paper-square
    base: ../mujoco/square.yaml
  # Wheels of 0.1 kg each: their spin inertia adds 15 % to the effective mass.
  - name: heavy-wheels-lemniscate
    scenario: {plant: {engine: mujoco, model: ../robots/heavy-wheels.xml}}
  - name: heavy-wheels-square
    base: ../mujoco/square.yaml
    scenario: {plant: {engine: mujoco, model: ../robots/heavy-wheels.xml}}
  # The centre of mass 3 cm ahead of the axle.
  - name: com-forward-lemniscate
    scenario: {plant: {engine: mujoco, model: ../robots/com-forward.xml}}
  - name: com-forward-square
    base: ../mujoco/square.yaml
    scenario: {plant: {engine: mujoco, model: ../robots/com-forward.xml}}
  # Tyre friction 0.3, with a torque range the tyres carry on it.
  - name: slippery-lemniscate
    scenario: {plant: {engine: mujoco, model: ../robots/slippery.xml}}
  - name: slippery-square
    base: ../mujoco/square.yaml
    scenario: {plant: {engine: mujoco, model: ../robots/slippery.xml}}
  # A caster that drags.
  - name: caster-drag-lemniscate
    scenario: {plant: {engine: mujoco, model: ../robots/caster-drag.xml}}
  - name: caster-drag-square
    base: ../mujoco/square.yaml
    scenario: {plant: {engine: mujoco, model: ../robots/caster-drag.xml}}
  # Bumps 2-3 mm high on the floor.
  - name: rough-floor-lemniscate
    scenario: {plant: {engine: mujoco, model: ../robots/rough-floor.xml}}
  - name: rough-floor-square
    base: ../mujoco/square.yaml
    scenario: {plant: {engine: mujoco, model: ../robots/rough-floor.xml}}
