<!--
  Rethink Robotics electric parallel gripper ("standard narrow" fingers, half-round tips): a
  test hand for `graspsim gripper add`, adapted from the robosuite 1.5.2 wheel's
  robosuite/models/assets/grippers/rethink_gripper.xml (MIT; see NOTICE) to graspsim's frame
  rules (docs/grippers.md). Meshes: that wheel's meshes/rethink_gripper/*.stl, decimated with
  trimesh (visual only).

  Frames (all in rethink_flange, the flange frame; site "mount" marks it). robosuite's
  gripper_base frame (fingers along its +z, closing along its y, the left finger on +y) is
  turned by a half turn about (1 -1 0)/sqrt2, quat (w x y z) 0 0.7071068 -0.7071068 0, so that
  robosuite (x, y, z) becomes graspsim (-y, -x, -z):
    - fingers hang along -z; the right finger sits on +x and opens along +x, the left one on
      -x; finger position q in 0..0.0394 m puts the pad inner faces at x = +-q, so the pad gap
      is 2 q (78.8 mm open, robosuite's open pose; robosuite's fingers stop 14 mm apart, these
      close until the pads meet);
    - pad boxes (robosuite's l/r_fingerpad_g0, half-sizes 0.004 0.0035 0.0165, the thickness
      now along x) centred at z = -0.1024;
    - site "grasp" = grasp frame: origin midway between the pad centres (0 0 -0.1024), +z
      approach (= -z of the flange), +x closing, y = z x x: quat 0 1 0 0.
  Colliders: robosuite's base cylinder (the palm), finger boxes (2 mm behind the pad faces)
  and pads; its fingertip boxes (0.2 mm behind the pad faces) and finger-slot blocks (inside
  the palm) are left out. Servos: robosuite's 20 N force limit and 100 N s/m damping, kp
  10000 N/m instead of 1000, and a closed target 5 mm past the stop, so that the servo
  squeezes at its limit on any width. Masses: robosuite's 0.3 kg base and 0.03 kg fingers,
  with plausible inertias (robosuite's are 3e-8 and 0.01 kg m^2).
-->
<mujoco model="rethink_gripper">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>

  <asset>
    <material name="base_grey" rgba="0.64 0.64 0.64 1" specular="0.5" shininess="0.25"/>
    <material name="finger_black" rgba="0.05 0.05 0.05 1" specular="0.5" shininess="0.25"/>
    <mesh name="base" file="electric_gripper_base.stl"/>
    <mesh name="finger" file="standard_narrow.stl"/>
    <mesh name="tip" file="half_round_tip.stl"/>
  </asset>

  <default>
    <default class="rethink">
      <default class="visual">
        <geom type="mesh" group="2" contype="0" conaffinity="0" density="0"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" rgba="0.4 0.4 0.9 0.4" condim="4"
              friction="0.8 0.01 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"/>
        <default class="pad">
          <geom size="0.004 0.0035 0.0165" rgba="0.9 0.4 0.4 0.5"/>
        </default>
      </default>
      <default class="finger">
        <joint type="slide" range="0 0.0394" damping="100" armature="1" frictionloss="1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="rethink_flange" childclass="rethink" gravcomp="1">
      <inertial pos="0 0 -0.03" mass="0.3" diaginertia="3e-4 3e-4 2e-4"/>
      <site name="mount" size="0.01" rgba="0.2 0.9 0.2 1" group="4"/>
      <site name="grasp" pos="0 0 -0.1024" quat="0 1 0 0" size="0.006" rgba="0.9 0.2 0.2 1"
            group="4"/>
      <geom name="base_visual" class="visual" mesh="base" material="base_grey"
            pos="0 0 -0.0194" quat="0 0.7071068 -0.7071068 0"/>
      <geom name="palm" class="collision" type="cylinder" size="0.029 0.05"
            pos="0 -0.004 -0.04" quat="0.7071068 0 0.7071068 0"/>

      <body name="right_finger_link" pos="-0.00855 0 -0.0444" gravcomp="1">
        <inertial pos="0.012 0 -0.04" mass="0.03" diaginertia="1e-5 1e-5 2e-6"/>
        <joint name="right_finger" class="finger" axis="1 0 0"/>
        <geom name="right_finger_visual" class="visual" mesh="finger" material="finger_black"
              quat="0 0.7071068 -0.7071068 0"/>
        <geom name="right_tip_visual" class="visual" mesh="tip" material="finger_black"
              pos="0.01725 0 -0.075" quat="0 0.7071068 -0.7071068 0"/>
        <geom name="right_finger_box" class="collision" pos="0.01725 0 -0.04"
              size="0.00675 0.005 0.0375"/>
        <geom name="right_pad" class="pad" pos="0.01255 0 -0.058"/>
      </body>

      <body name="left_finger_link" pos="0.00855 0 -0.0444" gravcomp="1">
        <inertial pos="-0.012 0 -0.04" mass="0.03" diaginertia="1e-5 1e-5 2e-6"/>
        <joint name="left_finger" class="finger" axis="-1 0 0"/>
        <geom name="left_finger_visual" class="visual" mesh="finger" material="finger_black"
              quat="0 -0.7071068 -0.7071068 0"/>
        <geom name="left_tip_visual" class="visual" mesh="tip" material="finger_black"
              pos="-0.01725 0 -0.075" quat="0 -0.7071068 -0.7071068 0"/>
        <geom name="left_finger_box" class="collision" pos="-0.01725 0 -0.04"
              size="0.00675 0.005 0.0375"/>
        <geom name="left_pad" class="pad" pos="-0.01255 0 -0.058"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="left_finger_link" body2="right_finger_link"/>
    <exclude body1="rethink_flange" body2="left_finger_link"/>
    <exclude body1="rethink_flange" body2="right_finger_link"/>
  </contact>

  <actuator>
    <position name="left_finger" joint="left_finger" kp="10000" kv="0" forcerange="-20 20"
              ctrlrange="-0.005 0.0394"/>
    <position name="right_finger" joint="right_finger" kp="10000" kv="0" forcerange="-20 20"
              ctrlrange="-0.005 0.0394"/>
  </actuator>
</mujoco>
