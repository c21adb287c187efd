<!--
  Robotiq 2F-85 adaptive gripper, graspsim's own MJCF. The linkage (pivots, joint ranges,
  armature, damping, the closing equality constraints, the tendon "split" and its servo gains
  and force limit) follows google-deepmind/mujoco_menagerie robotiq_2f85/2f85.xml; visual
  meshes from the robosuite 1.5.2 wheel (see NOTICE).

  Each finger is a four-bar linkage in the plane of the closing axis and the approach:
    - the driver (outer knuckle, with the outer finger fixed to it) turns about pivot A on the
      base, the spring link (inner knuckle) about pivot B;
    - the follower (inner finger, carrying the pad) hinges on the spring link's tip D and is
      pinned to the outer finger's tip C by a <connect> equality;
    - ABDC is a parallelogram, |AC| = |BD| = 57.5 mm, |AB| = |CD| = 19.0 mm, as Robotiq's URDF
      has it (its mimic joints turn the inner knuckle by the driver's angle and the inner finger
      by minus it); so the pad stays parallel to the closing axis while its centre moves along
      an arc of radius |AC|, 14 mm further out along the approach from fully open to closed,
      and the pads meet exactly at the driver's 0.8 rad stop. menagerie's follower pivot
      (0 -0.018 0.0065) lies 0.7 mm off the parallelogram and tilted the pads by up to 1.9
      degrees; graspsim's is (0 -0.0174011 0.005996), D = C + (B - A).
  The real finger is underactuated (its coupler leaves a spring-loaded stop when the inner
  finger meets an object first and the finger wraps the object); graspsim models the parallel
  pinch only, the coupler at its stop, i.e. fixed to the driver.
  The two drivers are held equal by a <joint> equality; one servo drives their mean angle.

  Frames (all in robotiq_flange, the flange frame; site "mount" marks it):
    - body "base" (menagerie's base, 10.8 mm below the flange: the coupling) holds the linkage
      in its y-z plane, fingers along its +z; a half turn about (1 1 0)/sqrt2 (quat 0 0.7071068
      0.7071068 0) maps its +z to -z (fingers hang along -z) and its +y to +x: the right finger
      sits on +x and closes along -x, the left one on -x;
    - driver angle q in 0 (open, pad gap 85 mm) .. 0.8 rad (closed, pads meeting);
    - pad boxes (half-sizes 0.004 0.011 0.01875: menagerie's two pad boxes as one), their x the
      closing axis;
    - site "grasp" (0 0 -0.14815) = grasp frame: origin midway between the pad centres, at the
      middle of their arc along the approach (the pads lie 7.0 mm behind it fully open and
      7.0 mm beyond it at 0.71 rad, a 10 mm gap; in between the offset follows the arc), +z
      approach (= -z of robotiq_flange),
      +x closing direction (left finger to right finger), y = z x x: quat (w x y z) 0 1 0 0.
  Actuator: one position servo "fingers" on tendon "split" (the mean driver angle), ctrl 0 =
  fully open, 0.9 = closed (a target 0.1 rad past the 0.8 rad stop, so that the servo squeezes
  at its force limit on any width, as the hand's force-controlled close does).
  Collision geoms are primitives only (group 3); meshes are visual only (group 2).
-->
<mujoco model="gripper">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <asset>
    <material name="black" rgba="0.15 0.15 0.15 1" specular="0.5" shininess="0.3"/>
    <material name="metal" rgba="0.58 0.58 0.58 1" specular="0.5" shininess="0.3"/>
    <material name="silicone" rgba="0.19 0.19 0.19 1"/>
    <mesh name="base" file="robotiq_arg2f_base_link.stl"/>
    <mesh name="outer_knuckle" file="robotiq_arg2f_85_outer_knuckle.stl" scale="0.001 0.001 0.001"/>
    <mesh name="outer_finger" file="robotiq_arg2f_85_outer_finger.stl" scale="0.001 0.001 0.001"/>
    <mesh name="inner_knuckle" file="robotiq_arg2f_85_inner_knuckle.stl" scale="0.001 0.001 0.001"/>
    <mesh name="inner_finger" file="robotiq_arg2f_85_inner_finger.stl" scale="0.001 0.001 0.001"/>
    <mesh name="pad" file="robotiq_arg2f_85_pad_vis.stl" scale="0.001 0.001 0.001"/>
  </asset>

  <default>
    <default class="gripper">
      <joint axis="1 0 0"/>
      <default class="visual">
        <geom type="mesh" group="2" contype="0" conaffinity="0" density="0"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" rgba="0.4 0.4 0.9 0.4" condim="4"
              friction="0.8 0.01 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"/>
        <default class="pad">
          <geom size="0.004 0.011 0.01875" quat="0.7071068 0 0 0.7071068" pos="0 -0.0215 0.03227"
                rgba="0.9 0.4 0.4 0.5"/>
        </default>
      </default>
      <!-- menagerie's joint classes (the spring link's spring held its coupler at the stop;
           with the coupler fixed it is left out, its damping kept), plus armature 0.001 on
           the passive links: with their bare inertia (grams) the soft <connect> loops gave
           way under a held object's load and the pads wandered. The follower's pivot makes
           the linkage a parallelogram (see the header). -->
      <default class="driver">
        <joint range="0 0.8" armature="0.005" damping="0.1" solimplimit="0.95 0.99 0.001"
               solreflimit="0.005 1"/>
      </default>
      <default class="spring_link">
        <joint range="-0.29670597283 0.8" damping="0.00125" armature="0.001"/>
      </default>
      <default class="follower">
        <joint range="-0.872664 0.872664" pos="0 -0.0174011 0.005996" armature="0.001"
               solimplimit="0.95 0.99 0.001"
               solreflimit="0.005 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="robotiq_flange" childclass="gripper" gravcomp="1">
      <inertial pos="0 0 -0.0054" mass="0.05" diaginertia="2e-5 2e-5 3e-5"/>
      <site name="mount" size="0.01" rgba="0.2 0.9 0.2 1" group="4"/>
      <site name="grasp" pos="0 0 -0.14847" quat="0 1 0 0" size="0.006" rgba="0.9 0.2 0.2 1"
            group="4"/>
      <!-- The coupling plate between the flange and the base, 75 mm across. -->
      <geom name="coupling" class="collision" type="cylinder" pos="0 0 -0.0054"
            size="0.0375 0.0054"/>

      <body name="base" pos="0 0 -0.0108" quat="0 0.7071068 0.7071068 0" gravcomp="1">
        <inertial mass="0.777441" pos="0 -2.70394e-05 0.0354675" quat="1 -0.00152849 0 0"
                  diaginertia="0.000260285 0.000225381 0.000152708"/>
        <geom name="base_visual" class="visual" mesh="base" material="black"/>
        <!-- The housing, and its tapered front (the palm) between the knuckles. -->
        <geom name="housing" class="collision" pos="0 0 0.025" size="0.0375 0.042 0.025"/>
        <geom name="palm" class="collision" pos="0 0 0.07" size="0.0125 0.025 0.02"/>

        <!-- Right four-bar linkage (base +y = flange +x). -->
        <body name="right_driver" pos="0 0.0306011 0.054904" gravcomp="1">
          <inertial mass="0.0230" pos="0 0.03 0.012" diaginertia="1.2e-5 1.1e-5 2e-6"/>
          <joint name="right_driver" class="driver"/>
          <geom name="right_outer_knuckle_visual" class="visual" mesh="outer_knuckle"
                material="metal"/>
          <geom name="right_outer_finger_visual" class="visual" mesh="outer_finger"
                material="black" pos="0 0.0315 -0.0041"/>
          <geom name="right_outer_finger_box" class="collision" pos="0 0.0345 0.0194"
                size="0.0135 0.009 0.0295"/>
        </body>
        <body name="right_spring_link" pos="0 0.0132 0.0609" gravcomp="1">
          <inertial mass="0.0221642" pos="-8.65005e-09 0.0181624 0.0212658"
                    quat="0.663403 -0.244737 0.244737 0.663403"
                    diaginertia="8.96853e-06 6.71733e-06 2.63931e-06"/>
          <joint name="right_spring_link" class="spring_link"/>
          <geom name="right_inner_knuckle_visual" class="visual" mesh="inner_knuckle"
                material="black"/>
          <geom name="right_inner_knuckle_box" class="collision" pos="0 0.0185 0.022"
                quat="0.9394 -0.3428 0 0" size="0.0195 0.005 0.0287"/>
          <body name="right_follower" pos="0 0.055 0.0375" gravcomp="1">
            <inertial mass="0.016" pos="0 -0.0125 0.0165" diaginertia="3.2e-6 2.9e-6 7e-7"/>
            <joint name="right_follower" class="follower"/>
            <geom name="right_inner_finger_visual" class="visual" mesh="inner_finger"
                  material="black"/>
            <geom name="right_pad_visual" class="visual" mesh="pad" material="silicone"/>
            <!-- Recessed 8 mm behind the pad face so that only the pads touch the object. -->
            <geom name="right_inner_finger_box" class="collision" pos="0 -0.00575 0.01925"
                  size="0.0075 0.01175 0.02525"/>
            <geom name="right_pad" class="pad"/>
          </body>
        </body>

        <!-- Left four-bar linkage: the right one turned half about the base's z. -->
        <body name="left_driver" pos="0 -0.0306011 0.054904" quat="0 0 0 1" gravcomp="1">
          <inertial mass="0.0230" pos="0 0.03 0.012" diaginertia="1.2e-5 1.1e-5 2e-6"/>
          <joint name="left_driver" class="driver"/>
          <geom name="left_outer_knuckle_visual" class="visual" mesh="outer_knuckle"
                material="metal"/>
          <geom name="left_outer_finger_visual" class="visual" mesh="outer_finger"
                material="black" pos="0 0.0315 -0.0041"/>
          <geom name="left_outer_finger_box" class="collision" pos="0 0.0345 0.0194"
                size="0.0135 0.009 0.0295"/>
        </body>
        <body name="left_spring_link" pos="0 -0.0132 0.0609" quat="0 0 0 1" gravcomp="1">
          <inertial mass="0.0221642" pos="-8.65005e-09 0.0181624 0.0212658"
                    quat="0.663403 -0.244737 0.244737 0.663403"
                    diaginertia="8.96853e-06 6.71733e-06 2.63931e-06"/>
          <joint name="left_spring_link" class="spring_link"/>
          <geom name="left_inner_knuckle_visual" class="visual" mesh="inner_knuckle"
                material="black"/>
          <geom name="left_inner_knuckle_box" class="collision" pos="0 0.0185 0.022"
                quat="0.9394 -0.3428 0 0" size="0.0195 0.005 0.0287"/>
          <body name="left_follower" pos="0 0.055 0.0375" gravcomp="1">
            <inertial mass="0.016" pos="0 -0.0125 0.0165" diaginertia="3.2e-6 2.9e-6 7e-7"/>
            <joint name="left_follower" class="follower"/>
            <geom name="left_inner_finger_visual" class="visual" mesh="inner_finger"
                  material="black"/>
            <geom name="left_pad_visual" class="visual" mesh="pad" material="silicone"/>
            <geom name="left_inner_finger_box" class="collision" pos="0 -0.00575 0.01925"
                  size="0.0075 0.01175 0.02525"/>
            <geom name="left_pad" class="pad"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- MuJoCo skips parent-child pairs only when the parent moves: state them for a fixed
         base; the links of one finger overlap at their pins; the pads meet when closed. -->
    <exclude body1="base" body2="right_driver"/>
    <exclude body1="base" body2="left_driver"/>
    <exclude body1="base" body2="right_spring_link"/>
    <exclude body1="base" body2="left_spring_link"/>
    <exclude body1="right_driver" body2="right_follower"/>
    <exclude body1="left_driver" body2="left_follower"/>
    <exclude body1="right_driver" body2="right_spring_link"/>
    <exclude body1="left_driver" body2="left_spring_link"/>
    <exclude body1="left_follower" body2="right_follower"/>
  </contact>

  <tendon>
    <!-- menagerie's: the mean driver angle, the servo's torque split equally. -->
    <fixed name="split">
      <joint joint="right_driver" coef="0.5"/>
      <joint joint="left_driver" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <!-- Each follower pinned to its outer finger's tip C (the follower's origin), and the two
         drivers held equal (menagerie's constraints and solver parameters). -->
    <connect name="right_loop" body1="right_follower" body2="right_driver" anchor="0 0 0"
             solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <connect name="left_loop" body1="left_follower" body2="left_driver" anchor="0 0 0"
             solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint name="mirror" joint1="right_driver" joint2="left_driver" polycoef="0 1 0 0 0"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
  </equality>

  <actuator>
    <!-- menagerie's servo: kp 100 N m/rad and kv 10 N m s/rad on the tendon, force limit
         5 N m (2.5 N m a driver); menagerie scales ctrl 0..255 onto 0..0.8 rad, graspsim
         takes radians. -->
    <position name="fingers" tendon="split" kp="100" kv="10" forcerange="-5 5"
              ctrlrange="0 0.9"/>
  </actuator>
</mujoco>
