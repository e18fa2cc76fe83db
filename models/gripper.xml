<!-- knuckle: the paper's gripper (docs/gripper.md): two copies of finger.xml on a palm, facing each other,
     and an object on a table. SI units: m, kg, N, s, rad.

     Each finger's zero pose points outward and horizontal, and flexion turns it down, then inward
     (hinges about the finger's own +y, exactly as in finger.xml). So, relative to gravity, each
     finger is the single finger: without an object both reach finger.xml's angles (tested). The
     left finger is finger.xml turned 180° about z.
     The plant writes from the scenario: the gap between the finger bases (body_pos of left_base and
     right_base), the object (which of ball/can/box is used, its size, mass and offset, the friction
     of links and object), the palm's height.
     Contact (docs/DESIGN.md §3, what held objects in 2.2.2): elliptic cones, impratio 10, condim 4,
     10 noslip iterations (without them a held object creeps down: static friction is soft);
     the objects' contacts stiffer than the default (solref 0.004 s: at 0.02 s a light link
     sank 1.6 mm into the object). Each link has a touch sensor on an invisible site.
     Collision bits: links contype 2 / conaffinity 0 (never each other, never the palm), objects
     contype 1 / conaffinity 2|1 (the links and the table), table 1/1, palm none.
-->
<mujoco model="knuckle gripper">
  <compiler angle="degree"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="10" noslip_iterations="10"/>
  <visual>
    <global offwidth="1920" offheight="1080"/>
    <quality shadowsize="2048"/>
  </visual>
  <default>
    <joint type="hinge" axis="0 1 0" damping="0.005" armature="1e-5" limited="true"/>
    <default class="link">
      <geom type="capsule" density="1100" contype="2" conaffinity="0" condim="4" friction="1 0.005 0.0001"
            rgba="0.93 0.78 0.62 1" fluidshape="ellipsoid"/>
    </default>
    <!-- A touch sensor's volume: the link's capsule grown by 2 mm (a contact point lies half-way into
         the penetration, inside it). Invisible. -->
    <default class="touch">
      <site type="capsule" rgba="0 0 0 0" group="4"/>
    </default>
    <default class="object">
      <geom contype="1" conaffinity="3" condim="4" friction="1 0.005 0.0001" density="100" rgba="0.85 0.35 0.2 1" fluidshape="ellipsoid"
            solref="0.004 1" priority="1"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.92 0.93 0.95" rgb2="0.82 0.84 0.88" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.86 0.89 0.94" rgb2="0.42 0.47 0.56" width="256" height="256"/>
  </asset>
  <worldbody>
    <light pos="0.05 -0.4 0.6" dir="0 0.6 -0.8" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="0.4 0.4 0.01" material="grid" contype="0" conaffinity="0"/>
    <geom name="table" type="box" pos="0 0 0.05" size="0.2 0.12 0.05" contype="1" conaffinity="1" rgba="0.55 0.45 0.35 1"/>
    <body name="palm" pos="0 0 0.21">
      <!-- The palm rides a vertical slide under a stiff position servo (sag m g / kp < 1 mm). -->
      <joint name="lift" type="slide" axis="0 0 1" range="-0.05 0.15" damping="20" armature="0.01"/>
      <geom name="palm" type="box" pos="0 0 0.012" size="0.06 0.02 0.01" mass="0.2" contype="0" conaffinity="0"
            rgba="0.3 0.3 0.35 1"/>
      <body name="left_base" pos="-0.0375 0 0" quat="0 0 0 1">
        <body name="left_proximal">
          <joint name="left_proximal" range="-20 120"/>
          <geom name="left_proximal" class="link" fromto="0 0 0 0.05 0 0" size="0.008"/>
          <site name="left_proximal_touch" class="touch" fromto="0 0 0 0.05 0 0" size="0.010"/>
          <body name="left_middle" pos="0.05 0 0">
            <joint name="left_middle" range="-20 115"/>
            <geom name="left_middle" class="link" fromto="0 0 0 0.035 0 0" size="0.007"/>
            <site name="left_middle_touch" class="touch" fromto="0 0 0 0.035 0 0" size="0.009"/>
            <body name="left_distal" pos="0.035 0 0">
              <joint name="left_distal" range="-20 100"/>
              <geom name="left_distal" class="link" fromto="0 0 0 0.025 0 0" size="0.006"/>
              <site name="left_distal_touch" class="touch" fromto="0 0 0 0.025 0 0" size="0.008"/>
            </body>
          </body>
        </body>
      </body>
      <body name="right_base" pos="0.0375 0 0">
        <body name="right_proximal">
          <joint name="right_proximal" range="-20 120"/>
          <geom name="right_proximal" class="link" fromto="0 0 0 0.05 0 0" size="0.008"/>
          <site name="right_proximal_touch" class="touch" fromto="0 0 0 0.05 0 0" size="0.010"/>
          <body name="right_middle" pos="0.05 0 0">
            <joint name="right_middle" range="-20 115"/>
            <geom name="right_middle" class="link" fromto="0 0 0 0.035 0 0" size="0.007"/>
            <site name="right_middle_touch" class="touch" fromto="0 0 0 0.035 0 0" size="0.009"/>
            <body name="right_distal" pos="0.035 0 0">
              <joint name="right_distal" range="-20 100"/>
              <geom name="right_distal" class="link" fromto="0 0 0 0.025 0 0" size="0.006"/>
              <site name="right_distal_touch" class="touch" fromto="0 0 0 0.025 0 0" size="0.008"/>
            </body>
          </body>
        </body>
      </body>
    </body>
    <!-- The objects: the plant uses one and parks the others off the table's far end. -->
    <body name="ball" pos="0 0 0.11">
      <freejoint name="ball"/>
      <geom name="ball" class="object" type="sphere" size="0.01"/>
    </body>
    <body name="can" pos="0.5 0 0.145">
      <freejoint name="can"/>
      <geom name="can" class="object" type="cylinder" size="0.045 0.02" quat="0.7071068 0.7071068 0 0"
            rgba="0.25 0.45 0.8 1"/>
    </body>
    <body name="box" pos="0.5 0.2 0.145">
      <freejoint name="box"/>
      <geom name="box" class="object" type="box" size="0.02 0.02 0.02" rgba="0.3 0.65 0.35 1"/>
    </body>
  </worldbody>
  <tendon>
    <fixed name="left_flexor">
      <joint joint="left_proximal" coef="-0.001"/>
      <joint joint="left_middle" coef="-0.001"/>
      <joint joint="left_distal" coef="-0.001"/>
    </fixed>
    <fixed name="right_flexor">
      <joint joint="right_proximal" coef="-0.001"/>
      <joint joint="right_middle" coef="-0.001"/>
      <joint joint="right_distal" coef="-0.001"/>
    </fixed>
  </tendon>
  <sensor>
    <!-- Per-link contact sensors: the summed normal force of the contacts inside each
         link's touch site, N. Order: left proximal, middle, distal, then right. -->
    <touch name="left_proximal_touch" site="left_proximal_touch"/>
    <touch name="left_middle_touch" site="left_middle_touch"/>
    <touch name="left_distal_touch" site="left_distal_touch"/>
    <touch name="right_proximal_touch" site="right_proximal_touch"/>
    <touch name="right_middle_touch" site="right_middle_touch"/>
    <touch name="right_distal_touch" site="right_distal_touch"/>
  </sensor>
  <actuator>
    <!-- Stateless first: tensions and the lift; then the six filtered knuckles. Address by name. -->
    <motor name="left_tension" tendon="left_flexor" gear="-1" ctrllimited="true" ctrlrange="0 150"/>
    <motor name="right_tension" tendon="right_flexor" gear="-1" ctrllimited="true" ctrlrange="0 150"/>
    <position name="lift" joint="lift" kp="5000" ctrllimited="true" ctrlrange="-0.05 0.15"/>
    <general name="left_knuckle1" joint="left_proximal" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="left_knuckle2" joint="left_middle" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="left_knuckle3" joint="left_distal" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="right_knuckle1" joint="right_proximal" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="right_knuckle2" joint="right_middle" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
    <general name="right_knuckle3" joint="right_distal" dyntype="filter" dynprm="0.05" gaintype="affine" gainprm="0 -0.03 0"
             biastype="affine" biasprm="0 -0.1 0" ctrllimited="true" ctrlrange="0 5"/>
  </actuator>
</mujoco>
