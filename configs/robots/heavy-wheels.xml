<!--
  anpc: heavy-wheels.xml, paper.xml with 0.1 kg wheels.
  Derived from paper.xml; what differs: wheel mass 0.005 to 0.1 kg (solid discs); chassis mass lowered so the
  total stays 0.65 kg.
  Numbers computed, then measured in MuJoCo 2.2.2; every number is explained below.

  CONVENTIONS (shared by paper.xml and all its variants)
  - Body "chassis" carries the freejoint "root". Its frame origin is the axle centre at axle height, so at rest
    its z is the wheel radius r = 0.033 m (qpos0 z = 0.033). Forward is +x, the robot's left is +y.
  - "right_wheel" body/hinge at y = -L/2, "left_wheel" at y = +L/2 (L = 0.105 m); hinge axis +y, so a positive
    joint velocity of both wheels drives the robot forward (+x).
  - Motors "right_motor", "left_motor": gear 1, ctrl = wheel torque [N m], ctrlrange = the torque limit.
  - The catalogue model (v' = (tau_L + tau_R)/(M r), w' = L (tau_L - tau_R)/(2 r I)) turns counter-clockwise for
    a larger tau_L; here a larger torque on the +y wheel turns clockwise, so the catalogue tau_L drives
    right_motor (wheel at -y) and tau_R drives left_motor (wheel at +y). With that mapping both agree in sign.
  - qpos layout: root (7), right_wheel, left_wheel, yaw_inertia_roll, yaw_inertia_pitch.

  WHOLE-ROBOT FIGURES
  - mass M = 0.65 kg = chassis 0.43 + 2 wheels x 0.1 + caster 0.01 + yaw-inertia disc 0.01.
  - centre of mass at x = 0 m, y = 0, z = 0 in the chassis frame (axle height).
  - yaw inertia about the vertical axis through the axle centre I = 0.36 kg m^2 =
    wheels 2 x (2.723e-05 + m_w (L/2)^2) = 0.0006057, caster 3.64e-05, chassis plate 0.001036 (incl. its COM offset),
    yaw-inertia disc 0.358321.
  - HEAVY wheels: 0.1 kg each, solid discs of radius r (spin inertia 0.5*0.1*0.033^2 = 5.445e-5 kg m^2). The total
    mass is kept at 0.65 kg (the chassis is lighter) and the yaw inertia at 0.36; the wheel spin inertia adds
    2*Iw/r^2 = 0.1 kg of effective mass in straight motion (0.65 to 0.75 kg: acceleration x 0.867) and
    2*Iw*(L/2r)^2 = 2.76e-4 kg m^2 of effective yaw inertia (x 0.9992).

  WHY A SEPARATE YAW-INERTIA DISC: I = 0.36 kg m^2 on 0.65 kg is a radius of gyration of sqrt(0.36/0.65) = 0.74 m,
  some 14 times the half-track L/2. A rigid body must satisfy Ixx + Iyy >= Izz, so putting 0.36 in the chassis forces
  roll + pitch inertia >= 0.36 (a disc 2 m across). Tried that way, the chassis acts like some 50 kg at the caster
  and wheel contacts (0.18/0.06^2, 0.18/0.0525^2): pitching onto a skid or a wheel meeting a bump throws the
  wheels off the floor. So the chassis
  keeps a realistic plate inertia (0.15 m x 0.08 m x 0.03 m) and the yaw inertia sits in body "yaw_inertia", a disc
  (Izz = 0.35832, Ixx = Iyy = Izz/2) hung at the axle centre on two hinges (roll about x, pitch about y): it turns
  with the chassis in yaw but need not follow its small roll/pitch. A weak spring/damper on those hinges
  (stiffness 0.2 N m/rad, damping 0.05 N m s/rad; period about 6 s) keeps the disc aligned with the chassis over
  long runs (without it the disc tilted 0.5 rad in 120 s of turning, changing the yaw inertia).

  SUPPORT: two drive wheels, a frictionless rear caster ball at x = -0.06 and a frictionless front skid at x = 0.06.
  With the COM on the axle the wheels carry all the weight; the caster/skid only stop the chassis pitching under
  the motor reaction torque (forward torque pitches nose-up onto the rear caster, braking nose-down onto the
  front skid), loading it with (tau_R + tau_L)/0.06 and unloading the wheels by as much. The leg on the COM's
  side (the rear caster when the COM is on the axle) touches the floor at rest, the other has a clearance
  (here front 0.0001 m, rear 0 m): four legs in one plane let the robot rest tilted on three of them with a
  drive wheel in the air. The clearance is small (0.1 mm in paper.xml) and the leg with the clearance has a
  softer contact (solref "0.02 1", a bumper): with 0.5 mm and the
  stiff contact, the chassis pitched across the gap under a 0.05 N m braking torque and hit the skid hard enough to
  unload the tyres, which then spun up (the wheels have almost no inertia) and slid.
  Caster and skid are spheres with condim 1 (normal force only) unless stated otherwise.

  CONTACT: tyres are spheres of radius r (one contact point, no scrub torque: the catalogue has none); condim 3
  (sliding friction, no torsional/rolling friction), friction 1. The floor and bumps have friction 0 and
  condim 1, so the other geom of each pair decides (MuJoCo takes the max of the two).
  solref "0.005 1": time constant 5 ms (>= 2 timesteps), critically damped; solimp "0.95 0.99 0.001": impedance 0.95-0.99.
  The defaults (0.02 1 / 0.9 0.95) sink the tyres 0.2 mm; these sink them ~16 um, and the tyre contact point
  creeps at only ~1.5e-5 m/s per mN m of wheel torque (7.5e-5 m/s at 0.005 N m): rolling without slip.
  cone elliptic: with the pyramidal cone the measured turning traction limit was 30 % below mu N r and a
  sliding wheel pushed the robot off the floor. Tyre margin 1.122e-05 m = the tyres' equilibrium penetration, fitted so
  that at qpos0 (z = r, no penetration) the contact already carries the weight: no settling, no normal-force ramp
  at t = 0 (during which the nearly inertia-free wheels would spin up), and the lever arm is exactly r.
  Wheel hinges: no damping, no armature (none is needed for stability with Euler at 2 ms).

  TIMESTEP / INTEGRATOR: 0.002 s, semi-implicit Euler (MuJoCo's default). Its position bias, a t dt / 2, is 2e-3 of
  the distance of a straight acceleration; on paper.xml over 200 s of PRBS excitation it stays within 0.26 mm of
  Euler at 1 ms, and the lemniscate tracks as at 1 ms (1.16 / 1.90 mm after the transient), at half the cost
  (`anpc simulate --prbs --duration 200`: 1.15 against 2.28 s). The contacts' time constant, 5 ms, is more than
  two steps.

  TORQUE LIMIT (ctrlrange): the smallest per-wheel torque at which a tyre contact point slides faster than 5 mm/s
  for more than 10 ms, torque held from rest for 2 s (bisection), measured in this file:
  forward (tau_R = tau_L > 0) 0.07379 N m, reverse 0.07049 N m, pure turning (tau_R = -tau_L) 0.1053 N m.
  Higher than paper.xml (0.067/0.061) because part of the torque spins up the wheels themselves.
  ctrlrange = +-0.055 N m: 0.8 x 0.07049 (the lowest) = 0.05639, rounded down to a multiple of 5 mN m (78 % of the limit).
-->
<mujoco model="anpc-heavy-wheels">
  <compiler angle="radian" inertiafromgeom="false"/>  <!-- every inertia below is explicit -->
  <option timestep="0.002" integrator="Euler" cone="elliptic" impratio="1"/>
  <default>
    <geom solref="0.005 1" solimp="0.95 0.99 0.001" contype="2" conaffinity="1"/>  <!-- robot geoms collide with the floor only -->
    <default class="ground"><geom contype="1" conaffinity="2" friction="0 0 0" condim="1" rgba="0.6 0.6 0.55 1"/></default>
    <default class="visual"><geom contype="0" conaffinity="0" group="1"/></default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" class="ground" type="plane" size="0 0 0.05"/>
    <body name="chassis" pos="0 0 0.033">  <!-- frame origin = axle centre, at axle height r above the floor -->
      <freejoint name="root"/>
      <!-- chassis plate 0.43 kg, plate inertia (0.15 x 0.08 x 0.03 m box); COM placed so that the whole robot's
           COM is at x = 0, z = 0 (it offsets the caster's mass: 10 g at x = -0.06, z = -0.023) -->
      <inertial pos="0.00139534884 0 0.000534883721" mass="0.43" diaginertia="0.000261583333 0.0008385 0.00103558333"/>
      <geom name="chassis_shell" class="visual" type="box" size="0.06 0.035 0.012" pos="0 0 0.016" rgba="0.3 0.5 0.8 1"/>
      <!-- front skid: frictionless point support 6 cm ahead, bottom 0.0001 m above the floor at rest -->
      <geom name="front_skid" type="sphere" size="0.01" pos="0.06 0 -0.0229" friction="0 0 0" condim="1" solref="0.02 1" rgba="0.8 0.8 0.8 1"/>
      <body name="right_wheel" pos="0 -0.0525 0">  <!-- y = -L/2 -->
        <joint name="right_wheel" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.1" diaginertia="2.7225e-05 5.445e-05 2.7225e-05"/>
        <geom name="right_tyre" type="sphere" size="0.033" friction="1 0 0" condim="3" margin="1.122e-05" rgba="0.15 0.15 0.15 0.4"/>
        <geom class="visual" type="cylinder" size="0.033 0.006" euler="1.5707963 0 0" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="left_wheel" pos="0 0.0525 0">  <!-- y = +L/2 -->
        <joint name="left_wheel" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.1" diaginertia="2.7225e-05 5.445e-05 2.7225e-05"/>
        <geom name="left_tyre" type="sphere" size="0.033" friction="1 0 0" condim="3" margin="1.122e-05" rgba="0.15 0.15 0.15 0.4"/>
        <geom class="visual" type="cylinder" size="0.033 0.006" euler="1.5707963 0 0" rgba="0.1 0.1 0.1 1"/>
      </body>
      <!-- yaw-inertia disc (see the header): Izz = I - everything else about the axle centre -->
      <body name="yaw_inertia" pos="0 0 0">
        <joint name="yaw_inertia_roll" type="hinge" axis="1 0 0" stiffness="0.2" damping="0.05"/>
        <joint name="yaw_inertia_pitch" type="hinge" axis="0 1 0" stiffness="0.2" damping="0.05"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.17916174 0.17916174 0.358321479"/>
      </body>
      <!-- rear caster ball: 10 g, radius 0.01 m, 6 cm behind the axle, bottom 0 m above the floor at rest;
           friction 0, condim 1 -->
      <body name="caster" pos="-0.06 0 -0.023">
        <inertial pos="0 0 0" mass="0.01" diaginertia="4e-07 4e-07 4e-07"/>
        <geom name="caster_ball" type="sphere" size="0.01" friction="0 0 0" condim="1" rgba="0.8 0.8 0.8 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- ctrl = wheel torque [N m]; range = the torque limit (see the header). Catalogue: tau_L -> right_motor, tau_R -> left_motor -->
    <motor name="right_motor" joint="right_wheel" gear="1" ctrllimited="true" ctrlrange="-0.055 0.055"/>
    <motor name="left_motor" joint="left_wheel" gear="1" ctrllimited="true" ctrlrange="-0.055 0.055"/>
  </actuator>
  <keyframe>
    <!-- the rest pose: chassis at the origin, z = r, heading +x, wheels at 0 -->
    <key name="rest" qpos="0 0 0.033 1 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
