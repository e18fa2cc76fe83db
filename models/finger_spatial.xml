<!-- knuckle: the finger with a spatial tendon, the more realistic variant of finger.xml.
     Same links, joints, knuckles and numbers; only the tendon differs (see the tendon section).
     SI units: m, kg, N, s, rad.

     Three capsule links (50, 35, 25 mm) on hinge joints about +y, in the vertical x-z plane.
     Positive angles flex the finger: they turn +x towards -z, the palm side, where the tendon runs.
     The plant writes K0, α, θ0, the fill time, the moment arms and the noise onto the loaded
     model; the numbers below are placeholders with θ0 = 0, K0 = 0.1 N·m/rad, α = 0.3 /psi.
-->
<mujoco model="knuckle finger, spatial tendon">
  <compiler angle="degree"/>
  <!-- 1 ms steps: the stiffest joint (250 N·mm/rad) with the armature below has ω·dt ≈ 0.15,
       well inside explicit stability for the actuators' spring forces; Euler treats joint damping
       implicitly, so heavy damping costs nothing in stability. -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <visual>
    <!-- Offscreen buffer for headless rendering (fixed at context creation). -->
    <global offwidth="1920" offheight="1080"/>
    <quality shadowsize="2048"/>
  </visual>
  <default>
    <!-- damping 0.005 N·m·s/rad: over-critical for every link (critical ≈ 2 sqrt(K I) ≈ 0.002 for the
         proximal chain), so a step settles without ringing in ~0.6 s simulated.
         armature 1e-5 kg·m²: the links' own inertia about their joints is only 1e-6 to 1e-5 kg·m²;
         without it the explicit spring forces ring at ~300 rad/s and a 1 ms step is marginal.
         Ranges: a finger bends a little backwards and up to 110-120°, like a human finger. -->
    <joint type="hinge" axis="0 1 0" damping="0.005" armature="1e-5" limited="true"/>
    <!-- Silicone-and-plastic density (Dragonskin 10 is 1070 kg/m³, printed PLA 1240; the paper gives
         neither its links' material nor their sizes, so 1100 and DESIGN's 50/35/25 mm are assumptions).
         Under water (plant.medium) a link weighs (1100 − 1000)/1100 = 9 % of its weight in air.
         fluidshape="ellipsoid": the geom meets the medium (MuJoCo's drag and added mass; the plant
         adds its buoyancy, which 2.2.2's fluid model lacks). The finger's geoms never collide. -->
    <geom type="capsule" density="1100" contype="0" conaffinity="0" rgba="0.93 0.78 0.62 1" fluidshape="ellipsoid"/>
    <site size="0.0015" rgba="0.9 0.2 0.2 1"/>
    <!-- A 1 mm pulley on each joint axis (massless, never colliding): the tendon wraps it on the
         palm side, which keeps the moment arm at 1 mm while it wraps. -->
    <default class="pulley">
      <geom type="cylinder" size="0.001" fromto="0 -0.004 0 0 0.004 0" mass="0" rgba="0.4 0.4 0.45 1" fluidshape="none"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.92 0.93 0.95" rgb2="0.82 0.84 0.88" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.86 0.89 0.94" rgb2="0.42 0.47 0.56" width="256" height="256"/>
  </asset>
  <worldbody>
    <light pos="0.05 -0.4 0.5" dir="0 0.6 -0.8" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" pos="0 0 0" size="0.3 0.3 0.01" material="grid" contype="0" conaffinity="0"/>
    <body name="base" pos="0 0 0.12">
      <geom name="base" type="box" size="0.015 0.012 0.012" pos="-0.015 0 0" rgba="0.3 0.3 0.35 1"/>
      <site name="t0" pos="-0.0015 0 0"/>
      <body name="proximal">
        <joint name="proximal" range="-20 120"/>
        <geom name="proximal" fromto="0 0 0 0.05 0 0" size="0.008"/>
        <geom name="pulley1" class="pulley"/>
        <site name="side1" pos="0 0 -0.003"/>
        <site name="t1a" pos="0.0015 0 0"/>
        <site name="t1b" pos="0.0485 0 0"/>
        <body name="middle" pos="0.05 0 0">
          <joint name="middle" range="-20 115"/>
          <geom name="middle" fromto="0 0 0 0.035 0 0" size="0.007"/>
          <geom name="pulley2" class="pulley"/>
          <site name="side2" pos="0 0 -0.003"/>
          <site name="t2a" pos="0.0015 0 0"/>
          <site name="t2b" pos="0.0335 0 0"/>
          <body name="distal" pos="0.035 0 0">
            <joint name="distal" range="-20 100"/>
            <geom name="distal" fromto="0 0 0 0.025 0 0" size="0.006"/>
            <geom name="pulley3" class="pulley"/>
            <site name="side3" pos="0 0 -0.003"/>
            <site name="t3" pos="0.0015 0 0"/>
            <site name="t3end" pos="0.015 0 0"/>
            <site name="tip" pos="0.031 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <!-- Routed along the links' axes through sites 1.5 mm either side of each joint and around the
         palm side of each 1 mm pulley. While the tendon wraps a pulley its length changes by exactly
         -r dθ, Eq. 1's arm of 1 mm. It wraps only while the straight chord between the two sites
         would cut the pulley, d sin(θ/2) < r with d = 1.5 mm: up to θ = 2 asin(1/1.5) = 83.6°.
         Beyond, the tendon bowstrings and the arm grows as d sin(θ/2) (1.23 mm at 110°). The
         scenario's moment_arm_mm does not apply to this model: its geometry sets the arms. -->
    <spatial name="flexor" width="0.0006" rgba="0.85 0.2 0.2 1">
      <site site="t0"/>
      <geom geom="pulley1" sidesite="side1"/>
      <site site="t1a"/>
      <site site="t1b"/>
      <geom geom="pulley2" sidesite="side2"/>
      <site site="t2a"/>
      <site site="t2b"/>
      <geom geom="pulley3" sidesite="side3"/>
      <site site="t3"/>
      <site site="t3end"/>
    </spatial>
  </tendon>
  <actuator>
    <!-- Stateless before stateful: the control vector is [T, P1, P2, P3]; address by name.
         gear -1 on a tendon that shortens with flexion: positive tension flexes (qfrc_j = +r_j T). -->
    <motor name="tension" tendon="flexor" gear="-1" ctrllimited="true" ctrlrange="0 150"/>
    <!-- τ = gain·act + bias = -K0 (1 + α P)(θ - θ0): gainprm = [K0 α θ0, -K0 α, 0],
         biasprm = [K0 θ0, -K0, 0]; act follows P (psi) with the hydraulic fill time constant. -->
    <general name="knuckle1" joint="proximal" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="knuckle2" joint="middle" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="knuckle3" joint="distal" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
  </actuator>
</mujoco>
