<!--
  anpc: rough-floor.xml, paper.xml on a floor with small bumps.
  Derived from paper.xml; what differs: 150 bumps 2-3 mm high in x in [-0.5, 2], y in [-1.5, 1.5] (none within 0.2
  m of the origin); the front skid clearance is raised from 0.5 mm to 4 mm so that the rear caster riding over a 3
  mm bump does not put the front skid on the floor and lift the drive wheels.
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
  - mass M = 0.65 kg = chassis 0.62 + 2 wheels x 0.005 + caster 0.01 + yaw-inertia disc 0.01.
  - centre of mass at x = 0 m, y = 0, z = 0 in the chassis frame (axle height).
  - yaw inertia about the vertical axis through the axle centre I = 0.36 kg m^2 =
    wheels 2 x (1.25e-07 + m_w (L/2)^2) = 2.781e-05, caster 3.64e-05, chassis plate 0.001494 (incl. its COM offset),
    yaw-inertia disc 0.358442.
  - light wheels: 5 g each with the mass on a 1 cm hub (spin inertia 0.5*0.005*0.01^2 = 2.5e-7 kg m^2), so the
    wheels add only 2*Iw/r^2 = 0.46 g of effective mass (0.07 %) that the catalogue ignores.

  WHY A SEPARATE YAW-INERTIA DISC: I = 0.36 kg m^2 on 0.65 kg is a radius of gyration of sqrt(0.36/0.65) = 0.74 m,
  some 14 times the half-track L/2. A rigid body must satisfy Ixx + Iyy >= Izz, so putting 0.36 in the chassis forces
  roll + pitch inertia >= 0.36 (a disc 2 m across). Tried that way, the chassis acts like some 50 kg at the caster
  and wheel contacts (0.18/0.06^2, 0.18/0.0525^2): pitching onto a skid or a wheel meeting a bump throws the
  wheels off the floor. So the chassis
  keeps a realistic plate inertia (0.15 m x 0.08 m x 0.03 m) and the yaw inertia sits in body "yaw_inertia", a disc
  (Izz = 0.35844, Ixx = Iyy = Izz/2) hung at the axle centre on two hinges (roll about x, pitch about y): it turns
  with the chassis in yaw but need not follow its small roll/pitch. A weak spring/damper on those hinges
  (stiffness 0.2 N m/rad, damping 0.05 N m s/rad; period about 6 s) keeps the disc aligned with the chassis over
  long runs (without it the disc tilted 0.5 rad in 120 s of turning, changing the yaw inertia).

  SUPPORT: two drive wheels, a frictionless rear caster ball at x = -0.06 and a frictionless front skid at x = 0.06.
  With the COM on the axle the wheels carry all the weight; the caster/skid only stop the chassis pitching under
  the motor reaction torque (forward torque pitches nose-up onto the rear caster, braking nose-down onto the
  front skid), loading it with (tau_R + tau_L)/0.06 and unloading the wheels by as much. The leg on the COM's
  side (the rear caster when the COM is on the axle) touches the floor at rest, the other has a clearance
  (here front 0.004 m, rear 0 m): four legs in one plane let the robot rest tilted on three of them with a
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
  sliding wheel pushed the robot off the floor. Tyre margin 1.634e-05 m = the tyres' equilibrium penetration, fitted so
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
  forward (tau_R = tau_L > 0) 0.0043 N m, reverse 0.00538 N m, pure turning (tau_R = -tau_L) 0.1052 N m.
  On this floor the tyres slip whenever a wheel crosses a bump fast enough to leave the ground (the nearly
  inertia-free wheel spins up in the air and slides on landing), so the forward/reverse figures are the torques
  that reach the first bump fast enough, not a tyre limit. ctrlrange is therefore copied from paper.xml (same
  tyres, flat-floor limit).
  ctrlrange = +-0.045 N m, as paper.xml.
-->
<mujoco model="anpc-rough-floor">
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
    <!-- bumps: spherical caps of radius 1 m standing 2-3 mm out of the floor (about 14 cm across, edge slope 0.07),
         placed at random (seed 7) in x in [-0.5, 2], y in [-1.5, 1.5], none within 0.2 m of the origin -->
    <geom class="ground" type="sphere" size="1" pos="0.3096 -1.0475 -0.997349"/>
    <geom class="ground" type="sphere" size="1" pos="-0.3189 0.1076 -0.997634"/>
    <geom class="ground" type="sphere" size="1" pos="-0.355 0.0223 -0.997963"/>
    <geom class="ground" type="sphere" size="1" pos="0.5841 -1.2904 -0.997909"/>
    <geom class="ground" type="sphere" size="1" pos="0.5613 0.9806 -0.997876"/>
    <geom class="ground" type="sphere" size="1" pos="0.0581 0.3823 -0.997052"/>
    <geom class="ground" type="sphere" size="1" pos="0.9428 -0.31 -0.997024"/>
    <geom class="ground" type="sphere" size="1" pos="-0.3835 1.0754 -0.99771"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1394 -1.1466 -0.997692"/>
    <geom class="ground" type="sphere" size="1" pos="1.5403 -0.9578 -0.997418"/>
    <geom class="ground" type="sphere" size="1" pos="1.0973 -0.3828 -0.997452"/>
    <geom class="ground" type="sphere" size="1" pos="-0.343 -1.3212 -0.997794"/>
    <geom class="ground" type="sphere" size="1" pos="1.201 -0.2172 -0.997686"/>
    <geom class="ground" type="sphere" size="1" pos="0.9639 -0.1404 -0.9977"/>
    <geom class="ground" type="sphere" size="1" pos="1.4859 0.597 -0.997756"/>
    <geom class="ground" type="sphere" size="1" pos="0.9361 0.0756 -0.997125"/>
    <geom class="ground" type="sphere" size="1" pos="1.3236 -0.6362 -0.99702"/>
    <geom class="ground" type="sphere" size="1" pos="-0.2048 -0.2456 -0.997243"/>
    <geom class="ground" type="sphere" size="1" pos="-0.402 0.5046 -0.997235"/>
    <geom class="ground" type="sphere" size="1" pos="0.9326 1.1264 -0.997686"/>
    <geom class="ground" type="sphere" size="1" pos="1.2382 0.2831 -0.99742"/>
    <geom class="ground" type="sphere" size="1" pos="0.6405 1.0199 -0.997055"/>
    <geom class="ground" type="sphere" size="1" pos="0.6852 0.4925 -0.997939"/>
    <geom class="ground" type="sphere" size="1" pos="1.2537 0.4414 -0.997007"/>
    <geom class="ground" type="sphere" size="1" pos="1.5548 -0.6462 -0.997614"/>
    <geom class="ground" type="sphere" size="1" pos="1.1716 -1.4323 -0.997538"/>
    <geom class="ground" type="sphere" size="1" pos="-0.0799 -1.1487 -0.997941"/>
    <geom class="ground" type="sphere" size="1" pos="1.4206 -1.112 -0.997752"/>
    <geom class="ground" type="sphere" size="1" pos="0.4774 1.1143 -0.997919"/>
    <geom class="ground" type="sphere" size="1" pos="0.623 0.1483 -0.997117"/>
    <geom class="ground" type="sphere" size="1" pos="1.5482 1.092 -0.997722"/>
    <geom class="ground" type="sphere" size="1" pos="0.5382 -0.4237 -0.997116"/>
    <geom class="ground" type="sphere" size="1" pos="1.8943 -1.0472 -0.997824"/>
    <geom class="ground" type="sphere" size="1" pos="0.0799 -0.8 -0.997515"/>
    <geom class="ground" type="sphere" size="1" pos="0.9728 -0.7118 -0.997996"/>
    <geom class="ground" type="sphere" size="1" pos="0.5474 -0.3922 -0.997434"/>
    <geom class="ground" type="sphere" size="1" pos="1.8827 0.5715 -0.997485"/>
    <geom class="ground" type="sphere" size="1" pos="1.044 0.5286 -0.997946"/>
    <geom class="ground" type="sphere" size="1" pos="1.7488 0.8399 -0.997125"/>
    <geom class="ground" type="sphere" size="1" pos="1.4947 -0.3229 -0.997601"/>
    <geom class="ground" type="sphere" size="1" pos="-0.2412 0.4029 -0.997938"/>
    <geom class="ground" type="sphere" size="1" pos="-0.3316 -0.8737 -0.997838"/>
    <geom class="ground" type="sphere" size="1" pos="0.3501 -1.3423 -0.998"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1218 -1.1956 -0.997636"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4362 1.123 -0.997386"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1286 -0.7432 -0.997653"/>
    <geom class="ground" type="sphere" size="1" pos="0.4104 -1.1315 -0.997151"/>
    <geom class="ground" type="sphere" size="1" pos="1.9828 -0.102 -0.997516"/>
    <geom class="ground" type="sphere" size="1" pos="-0.2853 -1.1934 -0.997657"/>
    <geom class="ground" type="sphere" size="1" pos="0.1619 0.9866 -0.997839"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4423 1.353 -0.997472"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4324 0.0843 -0.997021"/>
    <geom class="ground" type="sphere" size="1" pos="1.6583 0.5886 -0.997739"/>
    <geom class="ground" type="sphere" size="1" pos="0.4167 -0.9989 -0.997228"/>
    <geom class="ground" type="sphere" size="1" pos="0.8315 0.8372 -0.99767"/>
    <geom class="ground" type="sphere" size="1" pos="0.0576 0.9345 -0.997015"/>
    <geom class="ground" type="sphere" size="1" pos="1.6316 0.9182 -0.997182"/>
    <geom class="ground" type="sphere" size="1" pos="1.3497 -0.8198 -0.997482"/>
    <geom class="ground" type="sphere" size="1" pos="0.3889 -1.4131 -0.997972"/>
    <geom class="ground" type="sphere" size="1" pos="0.1985 -0.7225 -0.997307"/>
    <geom class="ground" type="sphere" size="1" pos="1.8913 -0.1583 -0.997063"/>
    <geom class="ground" type="sphere" size="1" pos="1.9701 1.365 -0.997635"/>
    <geom class="ground" type="sphere" size="1" pos="0.0512 -0.8195 -0.997803"/>
    <geom class="ground" type="sphere" size="1" pos="0.0109 0.3722 -0.9971"/>
    <geom class="ground" type="sphere" size="1" pos="1.6011 -0.0616 -0.997347"/>
    <geom class="ground" type="sphere" size="1" pos="1.4991 -1.2457 -0.997339"/>
    <geom class="ground" type="sphere" size="1" pos="1.7744 0.8469 -0.99725"/>
    <geom class="ground" type="sphere" size="1" pos="0.6951 -0.9644 -0.997211"/>
    <geom class="ground" type="sphere" size="1" pos="0.3313 0.9025 -0.997028"/>
    <geom class="ground" type="sphere" size="1" pos="0.4896 -0.2958 -0.997053"/>
    <geom class="ground" type="sphere" size="1" pos="1.312 -0.99 -0.997873"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1221 1.2146 -0.997193"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1346 0.9795 -0.99702"/>
    <geom class="ground" type="sphere" size="1" pos="1.1432 -0.4488 -0.997451"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1725 -1.4573 -0.997029"/>
    <geom class="ground" type="sphere" size="1" pos="1.1242 0.0797 -0.997066"/>
    <geom class="ground" type="sphere" size="1" pos="0.5845 1.1152 -0.997174"/>
    <geom class="ground" type="sphere" size="1" pos="0.0276 -0.7445 -0.997707"/>
    <geom class="ground" type="sphere" size="1" pos="0.1013 0.2593 -0.997741"/>
    <geom class="ground" type="sphere" size="1" pos="0.5475 -1.1068 -0.99709"/>
    <geom class="ground" type="sphere" size="1" pos="0.3845 -0.1255 -0.997417"/>
    <geom class="ground" type="sphere" size="1" pos="1.7607 -0.2381 -0.997082"/>
    <geom class="ground" type="sphere" size="1" pos="0.7541 0.0955 -0.997476"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4532 -0.1796 -0.997817"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4902 0.8975 -0.997828"/>
    <geom class="ground" type="sphere" size="1" pos="0.6837 0.6756 -0.997444"/>
    <geom class="ground" type="sphere" size="1" pos="0.315 0.055 -0.997445"/>
    <geom class="ground" type="sphere" size="1" pos="1.4607 -1.1817 -0.99744"/>
    <geom class="ground" type="sphere" size="1" pos="0.1212 -0.6692 -0.997228"/>
    <geom class="ground" type="sphere" size="1" pos="0.7693 0.1852 -0.99724"/>
    <geom class="ground" type="sphere" size="1" pos="1.7812 -0.1703 -0.997387"/>
    <geom class="ground" type="sphere" size="1" pos="0.7639 0.0365 -0.997307"/>
    <geom class="ground" type="sphere" size="1" pos="0.6309 0.0999 -0.997522"/>
    <geom class="ground" type="sphere" size="1" pos="1.8538 0.5977 -0.997123"/>
    <geom class="ground" type="sphere" size="1" pos="1.8555 -0.7212 -0.99744"/>
    <geom class="ground" type="sphere" size="1" pos="1.8582 1.02 -0.997863"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1959 -0.1736 -0.997927"/>
    <geom class="ground" type="sphere" size="1" pos="0.1016 -1.2806 -0.997331"/>
    <geom class="ground" type="sphere" size="1" pos="1.4598 1.1911 -0.997846"/>
    <geom class="ground" type="sphere" size="1" pos="1.2903 0.4808 -0.997857"/>
    <geom class="ground" type="sphere" size="1" pos="1.7071 1.4026 -0.99778"/>
    <geom class="ground" type="sphere" size="1" pos="1.8813 -0.3052 -0.997513"/>
    <geom class="ground" type="sphere" size="1" pos="1.9747 0.9973 -0.997839"/>
    <geom class="ground" type="sphere" size="1" pos="0.5788 0.0468 -0.997661"/>
    <geom class="ground" type="sphere" size="1" pos="-0.0106 -0.5444 -0.997278"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4513 0.1622 -0.99756"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4548 -0.5055 -0.997376"/>
    <geom class="ground" type="sphere" size="1" pos="0.7807 -1.3071 -0.997015"/>
    <geom class="ground" type="sphere" size="1" pos="1.4709 1.4151 -0.997895"/>
    <geom class="ground" type="sphere" size="1" pos="0.1639 -1.3812 -0.997221"/>
    <geom class="ground" type="sphere" size="1" pos="0.1761 -1.1113 -0.997578"/>
    <geom class="ground" type="sphere" size="1" pos="1.7785 0.9569 -0.997741"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1266 1.2575 -0.997429"/>
    <geom class="ground" type="sphere" size="1" pos="1.251 -1.2316 -0.997942"/>
    <geom class="ground" type="sphere" size="1" pos="1.2205 -0.224 -0.997928"/>
    <geom class="ground" type="sphere" size="1" pos="1.8459 0.4033 -0.997198"/>
    <geom class="ground" type="sphere" size="1" pos="-0.2906 1.0687 -0.997933"/>
    <geom class="ground" type="sphere" size="1" pos="1.6569 -0.1387 -0.997661"/>
    <geom class="ground" type="sphere" size="1" pos="0.8827 1.28 -0.997732"/>
    <geom class="ground" type="sphere" size="1" pos="0.0961 -1.1716 -0.997839"/>
    <geom class="ground" type="sphere" size="1" pos="-0.3741 -0.8947 -0.997688"/>
    <geom class="ground" type="sphere" size="1" pos="0.2625 0.7785 -0.99771"/>
    <geom class="ground" type="sphere" size="1" pos="0.7502 -0.9663 -0.997653"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4546 -0.7487 -0.997985"/>
    <geom class="ground" type="sphere" size="1" pos="1.3327 0.1531 -0.997811"/>
    <geom class="ground" type="sphere" size="1" pos="0.6869 1.3039 -0.997894"/>
    <geom class="ground" type="sphere" size="1" pos="1.5473 -0.2035 -0.997505"/>
    <geom class="ground" type="sphere" size="1" pos="1.5865 -0.3207 -0.997493"/>
    <geom class="ground" type="sphere" size="1" pos="1.2194 1.4473 -0.997657"/>
    <geom class="ground" type="sphere" size="1" pos="1.5807 0.6202 -0.997364"/>
    <geom class="ground" type="sphere" size="1" pos="0.5117 -0.4573 -0.997946"/>
    <geom class="ground" type="sphere" size="1" pos="-0.1755 -1.2878 -0.997259"/>
    <geom class="ground" type="sphere" size="1" pos="0.139 -1.0103 -0.997916"/>
    <geom class="ground" type="sphere" size="1" pos="1.6032 1.1116 -0.997329"/>
    <geom class="ground" type="sphere" size="1" pos="0.2048 -0.7734 -0.997707"/>
    <geom class="ground" type="sphere" size="1" pos="0.6486 -1.0274 -0.997554"/>
    <geom class="ground" type="sphere" size="1" pos="0.1581 1.3854 -0.997027"/>
    <geom class="ground" type="sphere" size="1" pos="0.8677 -0.7667 -0.997034"/>
    <geom class="ground" type="sphere" size="1" pos="0.2739 -0.4302 -0.997999"/>
    <geom class="ground" type="sphere" size="1" pos="0.4541 -0.0761 -0.997497"/>
    <geom class="ground" type="sphere" size="1" pos="-0.4876 -0.7075 -0.99791"/>
    <geom class="ground" type="sphere" size="1" pos="0.4988 -1.375 -0.997978"/>
    <geom class="ground" type="sphere" size="1" pos="0.2606 -0.8016 -0.997414"/>
    <geom class="ground" type="sphere" size="1" pos="0.823 0.7516 -0.997342"/>
    <geom class="ground" type="sphere" size="1" pos="1.29 1.1373 -0.99761"/>
    <geom class="ground" type="sphere" size="1" pos="0.3153 1.4542 -0.997851"/>
    <geom class="ground" type="sphere" size="1" pos="1.3104 0.4297 -0.997956"/>
    <geom class="ground" type="sphere" size="1" pos="1.5882 1.1758 -0.997373"/>
    <geom class="ground" type="sphere" size="1" pos="1.3346 0.9367 -0.997861"/>
    <geom class="ground" type="sphere" size="1" pos="0.8094 0.0131 -0.997165"/>
    <body name="chassis" pos="0 0 0.033">  <!-- frame origin = axle centre, at axle height r above the floor -->
      <freejoint name="root"/>
      <!-- chassis plate 0.62 kg, plate inertia (0.15 x 0.08 x 0.03 m box); COM placed so that the whole robot's
           COM is at x = 0, z = 0 (it offsets the caster's mass: 10 g at x = -0.06, z = -0.023) -->
      <inertial pos="0.000967741935 0 0.000370967742" mass="0.62" diaginertia="0.000377166667 0.001209 0.00149316667"/>
      <geom name="chassis_shell" class="visual" type="box" size="0.06 0.035 0.012" pos="0 0 0.016" rgba="0.3 0.5 0.8 1"/>
      <!-- front skid: frictionless point support 6 cm ahead, bottom 0.004 m above the floor at rest -->
      <geom name="front_skid" type="sphere" size="0.01" pos="0.06 0 -0.019" friction="0 0 0" condim="1" solref="0.02 1" rgba="0.8 0.8 0.8 1"/>
      <body name="right_wheel" pos="0 -0.0525 0">  <!-- y = -L/2 -->
        <joint name="right_wheel" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.005" diaginertia="1.25e-07 2.5e-07 1.25e-07"/>
        <geom name="right_tyre" type="sphere" size="0.033" friction="1 0 0" condim="3" margin="1.634e-05" rgba="0.15 0.15 0.15 0.4"/>
        <geom class="visual" type="cylinder" size="0.033 0.006" euler="1.5707963 0 0" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="left_wheel" pos="0 0.0525 0">  <!-- y = +L/2 -->
        <joint name="left_wheel" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.005" diaginertia="1.25e-07 2.5e-07 1.25e-07"/>
        <geom name="left_tyre" type="sphere" size="0.033" friction="1 0 0" condim="3" margin="1.634e-05" rgba="0.15 0.15 0.15 0.4"/>
        <geom class="visual" type="cylinder" size="0.033 0.006" euler="1.5707963 0 0" rgba="0.1 0.1 0.1 1"/>
      </body>
      <!-- yaw-inertia disc (see the header): Izz = I - everything else about the axle centre -->
      <body name="yaw_inertia" pos="0 0 0">
        <joint name="yaw_inertia_roll" type="hinge" axis="1 0 0" stiffness="0.2" damping="0.05"/>
        <joint name="yaw_inertia_pitch" type="hinge" axis="0 1 0" stiffness="0.2" damping="0.05"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.17922202 0.17922202 0.35844204"/>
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
    <motor name="right_motor" joint="right_wheel" gear="1" ctrllimited="true" ctrlrange="-0.045 0.045"/>
    <motor name="left_motor" joint="left_wheel" gear="1" ctrllimited="true" ctrlrange="-0.045 0.045"/>
  </actuator>
  <keyframe>
    <!-- the rest pose: chassis at the origin, z = r, heading +x, wheels at 0 -->
    <key name="rest" qpos="0 0 0.033 1 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
