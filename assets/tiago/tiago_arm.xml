<!--
  PAL Robotics TIAGo, single arm, fixed base: graspsim's own MJCF.
  Kinematics, joint ranges, damping, masses and force limits from PAL Robotics' published description of the single-arm TIAGo (each body's
  pose in its parent as in the table, quaternions normalised); visual meshes from the
  robosuite 1.5.2 wheel (see NOTICE). Collision geoms are primitives (group 3), visuals meshes
  or primitives (group 2). The gripper is attached by graspsim.assets.robot at site
  "gripper_mount" of arm_7_link (gripper_link 0.076575 m along arm_7's z).

  World frame = base_link frame: origin on the floor under the base centre, +x forward, +z up.
  The wheeled base is represented by a static cylinder (no wheels, no mobility).
  Gravity compensation is routed through the actuators (actuatorgravcomp), as PAL's
  controllers do; it and the servo share the joint's force limit (actuatorfrcrange).
-->
<mujoco model="tiago">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <asset>
    <material name="white" rgba="0.9 0.9 0.9 1" specular="0.5" shininess="0.45"/>
    <material name="light_grey" rgba="0.7 0.7 0.7 1" specular="0.5" shininess="0.45"/>
    <material name="dark_grey" rgba="0.15 0.15 0.15 1" specular="0.5" shininess="0.45"/>
    <mesh name="torso_fix" file="torso_fix.stl"/>
    <mesh name="torso_lift" file="torso_lift_with_arm.stl"/>
    <mesh name="arm_1" file="arm_1.stl"/>
    <mesh name="arm_2" file="arm_2.stl"/>
    <mesh name="arm_3" file="arm_3.stl"/>
    <mesh name="arm_4" file="arm_4.stl"/>
    <mesh name="arm_5" file="arm_5-wrist-2017.stl"/>
    <mesh name="arm_6" file="arm_6-wrist-2017.stl"/>
  </asset>

  <default>
    <default class="tiago">
      <joint type="hinge" axis="0 0 1" actuatorgravcomp="true"/>
      <default class="visual">
        <geom type="mesh" group="2" contype="0" conaffinity="0" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" rgba="0.4 0.9 0.4 0.4" condim="4"
              friction="0.8 0.01 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"/>
      </default>
      <default class="big_joint">
        <joint damping="10" actuatorfrcrange="-43 43"/>
        <position kp="3000" kv="50" forcerange="-43 43"/>
      </default>
      <default class="mid_joint">
        <joint damping="10" actuatorfrcrange="-26 26"/>
        <position kp="3000" kv="50" forcerange="-26 26"/>
      </default>
      <default class="wrist_joint">
        <joint damping="1" armature="0.01" actuatorfrcrange="-6.6 6.6"/>
        <position kp="500" kv="5" forcerange="-6.6 6.6"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="tiago">
      <inertial pos="-0.01 -0.002 0.131" mass="47.112" diaginertia="2.074 2.245 0.897"/>
      <geom name="base_visual" class="visual" type="cylinder" pos="0 0 0.16" size="0.265 0.135"
            material="white"/>
      <geom name="base_collision" class="collision" type="cylinder" pos="0 0 0.16"
            size="0.265 0.135"/>
      <geom name="torso_fix_visual" class="visual" mesh="torso_fix" pos="-0.062 0 0.2915"
            material="light_grey"/>
      <geom name="torso_column_collision" class="collision" type="box" pos="-0.062 0 0.54"
            size="0.1 0.1 0.24"/>

      <body name="torso_lift_link" pos="-0.062 0 0.8885" gravcomp="1">
        <joint name="torso_lift_joint" type="slide" range="0 0.35" damping="2000"
               actuatorfrcrange="-500 500"/>
        <inertial pos="0.031711 -0.001004 -0.187315" mass="6.281737"
                  diaginertia="0.230972 0.235034 0.080705"/>
        <geom name="torso_lift_visual" class="visual" mesh="torso_lift" material="white"/>
        <geom name="torso_top" class="collision" type="box" pos="0.018 0 -0.0485"
              size="0.182 0.165 0.0515"/>
        <geom name="torso_column" class="collision" type="box" pos="-0.0175 0 -0.2835"
              size="0.1175 0.13 0.1835"/>
        <geom name="torso_shoulder" class="collision" type="box" pos="0.15 0.014 -0.225"
              size="0.055 0.05 0.035"/>
        <!-- The head (not modelled as a mechanism): one fixed box where it sits. -->
        <geom name="head_visual" class="visual" type="box" pos="0.2 0 0.11"
              size="0.09 0.11 0.11" material="white"/>
        <geom name="head_collision" class="collision" type="box" pos="0.2 0 0.11"
              size="0.09 0.11 0.11"/>

        <body name="arm_1_link" pos="0.15505 0.014 -0.151" quat="0.70710678 0 0 -0.70710678"
              gravcomp="1">
          <joint name="arm_1_joint" class="big_joint" range="0 2.74889"/>
          <inertial pos="0.061191 -0.022397 -0.012835" mass="1.56343"
                    diaginertia="0.00510233 0.00510233 0.00510233"/>
          <geom name="arm_1_visual" class="visual" mesh="arm_1" material="white"/>
          <geom name="arm_1_hub" class="collision" type="cylinder" pos="0 0 0.012"
                size="0.052 0.025"/>
          <geom name="arm_1_link_box" class="collision" type="box" pos="0.106 0.053 -0.031"
                size="0.071 0.034 0.052"/>

          <body name="arm_2_link" pos="0.125 0.0195 -0.031" quat="0.70710678 0.70710678 0 0"
                gravcomp="1">
            <joint name="arm_2_joint" class="big_joint" range="-1.5708 1.09083"/>
            <inertial pos="0.030432 0.000229 -0.005942" mass="1.8004"
                      diaginertia="0.00437229 0.00432701 0.0017837"/>
            <geom name="arm_2_visual" class="visual" mesh="arm_2" material="dark_grey"/>
            <geom name="arm_2_box" class="collision" type="box" pos="0.015 0 0.002"
                  size="0.067 0.052 0.054"/>

            <body name="arm_3_link" pos="0.0895 0 -0.0015" quat="0.5 -0.5 -0.5 0.5" gravcomp="1">
              <joint name="arm_3_joint" class="mid_joint" range="-3.53429 1.5708"/>
              <inertial pos="0.007418 -0.004361 -0.134194" mass="1.8"
                        diaginertia="0.0200771 0.0196154 0.00264853"/>
              <geom name="arm_3_visual" class="visual" mesh="arm_3" material="dark_grey"/>
              <geom name="arm_3_cylinder" class="collision" type="cylinder" pos="0 0 -0.1325"
                    size="0.052 0.1415"/>

              <body name="arm_4_link" pos="-0.02 -0.027 -0.222" quat="0.5 -0.5 -0.5 -0.5"
                    gravcomp="1">
                <joint name="arm_4_joint" class="mid_joint" range="-0.392699 2.35619"/>
                <inertial pos="-0.095658 0.014666 0.018133" mass="1.4327"
                          diaginertia="0.002040 0.008424 0.008686"/>
                <geom name="arm_4_visual" class="visual" mesh="arm_4" material="dark_grey"/>
                <geom name="arm_4_capsule" class="collision" type="capsule"
                      fromto="-0.15 0.02 0.027 0 0.01 0.02" size="0.052"/>

                <body name="arm_5_link" pos="-0.162 0.02 0.027" quat="0.70710678 0 -0.70710678 0"
                      gravcomp="1">
                  <!-- arm_5 is the one joint whose limit is 3 N m (TIAGO.md). -->
                  <joint name="arm_5_joint" class="wrist_joint" range="-2.0944 2.0944"
                         actuatorfrcrange="-3 3"/>
                  <inertial pos="0.001078 -0.000151 -0.077173" mass="0.935914"
                            diaginertia="0.00103619 0.000794527 0.000439824"/>
                  <geom name="arm_5_visual" class="visual" mesh="arm_5" material="light_grey"/>
                  <geom name="arm_5_capsule" class="collision" type="capsule"
                        fromto="0 0 0.04 0 0 0.13" size="0.06"/>

                  <body name="arm_6_link" pos="0 0 0.15" quat="0.5 -0.5 -0.5 -0.5" gravcomp="1">
                    <joint name="arm_6_joint" class="wrist_joint" range="-1.41372 1.41372"/>
                    <inertial pos="-0.000153 -0.003122 0.000183" mass="0.302758"
                              diaginertia="3.85419e-05 3.33205e-05 3.29226e-05"/>
                    <geom name="arm_6_visual" class="visual" mesh="arm_6" material="light_grey"/>
                    <geom name="arm_6_cylinder" class="collision" type="cylinder"
                          size="0.041 0.02"/>

                    <body name="arm_7_link" quat="0.5 0.5 0.5 0.5" gravcomp="1">
                      <joint name="arm_7_joint" class="wrist_joint" range="-2.0944 2.0944"/>
                      <!-- Includes the gripper housing (com 0.08 m out, inside it): the
                           attached gripper_link is given a negligible mass. -->
                      <inertial pos="-0.000173894 0.000176395 0.0817355" mass="1.00276"
                                diaginertia="0.0025841 0.0022568 0.000746434"/>
                      <site name="gripper_mount" pos="0 0 0.076575"
                            quat="0 -0.70710678 0.70710678 0" size="0.01" group="4"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- MuJoCo skips parent-child pairs only when the parent moves: base_link is static. -->
    <exclude body1="base_link" body2="torso_lift_link"/>
    <exclude body1="torso_lift_link" body2="arm_2_link"/>
    <exclude body1="torso_lift_link" body2="arm_3_link"/>
  </contact>

  <actuator>
    <position name="torso_lift_joint" joint="torso_lift_joint" kp="30000" kv="500"
              forcerange="-500 500" ctrlrange="0 0.35"/>
    <position name="arm_1_joint" joint="arm_1_joint" class="big_joint" ctrlrange="0 2.74889"/>
    <position name="arm_2_joint" joint="arm_2_joint" class="big_joint"
              ctrlrange="-1.5708 1.09083"/>
    <position name="arm_3_joint" joint="arm_3_joint" class="mid_joint"
              ctrlrange="-3.53429 1.5708"/>
    <position name="arm_4_joint" joint="arm_4_joint" class="mid_joint"
              ctrlrange="-0.392699 2.35619"/>
    <position name="arm_5_joint" joint="arm_5_joint" class="wrist_joint" forcerange="-3 3"
              ctrlrange="-2.0944 2.0944"/>
    <position name="arm_6_joint" joint="arm_6_joint" class="wrist_joint"
              ctrlrange="-1.41372 1.41372"/>
    <position name="arm_7_joint" joint="arm_7_joint" class="wrist_joint"
              ctrlrange="-2.0944 2.0944"/>
  </actuator>
</mujoco>
