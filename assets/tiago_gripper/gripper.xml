<!--
  PAL Robotics TIAGo parallel gripper, graspsim's own MJCF (figures from PAL Robotics' gripper description,
  visual meshes from the robosuite 1.5.2 wheel, see NOTICE).

  Frames (all in gripper_link, the flange frame; site "mount" marks it):
    - fingers hang along -z; the right finger sits on +x and opens along +x, the left one
      on -x and opens along -x; finger position q in 0..0.045 m, pad gap = 2 q;
    - pad boxes (half-sizes 0.005 0.025 0.055) centred at z = -0.165, inner faces at x = +-q;
    - site "grasp" = grasp frame: origin midway between the pad centres (0 0 -0.165),
      +z approach (= -z of gripper_link, palm out along the fingers), +x closing direction
      (left finger to right finger, = +x of gripper_link), y = z x x (= -y of gripper_link):
      a half turn about x, quat (w x y z) 0 1 0 0.
  Actuators: position servos on the fingers, ctrl 0.045 = fully open, 0 = closed.
  Collision geoms are primitives only (group 3); meshes are visual only (group 2).
-->
<mujoco model="gripper">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <asset>
    <material name="gripper_grey" rgba="0.25 0.25 0.27 1" specular="0.5" shininess="0.45"/>
    <material name="finger_white" rgba="0.85 0.85 0.85 1" specular="0.5" shininess="0.45"/>
    <mesh name="gripper_link" file="gripper_link.stl"/>
    <mesh name="right_finger" file="gripper_finger_link.stl"/>
    <!-- Mirroring x and y is a half turn about z: the left finger is the right one turned. -->
    <mesh name="left_finger" file="gripper_finger_link.stl" scale="-1 -1 1"/>
  </asset>

  <default>
    <default class="gripper">
      <default class="visual">
        <geom type="mesh" group="2" contype="0" conaffinity="0" density="0"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" rgba="0.4 0.4 0.9 0.4" condim="4"
              friction="0.8 0.01 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"/>
        <default class="pad">
          <geom size="0.005 0.025 0.055" rgba="0.9 0.4 0.4 0.5"/>
        </default>
      </default>
      <default class="finger">
        <!-- Damping 80 N s/m (TIAGO.md): with 16 N the fingers close at most 0.16 m/s. -->
        <joint type="slide" range="0 0.045" damping="80" armature="0.005"/>
        <!-- kp 10000 N/m: closed on anything wider than 3 mm the servo saturates at its 16 N
             effort limit, as a gripper squeezing at its set effort does (with kp 1000 a 12 mm
             mug handle was pressed with 6 N, and slipped). -->
        <position kp="10000" kv="20" forcerange="-16 16" ctrlrange="0 0.045"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="gripper_link" childclass="gripper" gravcomp="1">
      <!-- Housing taken as a solid 0.104 x 0.078 x 0.116 m box of 0.6 kg. -->
      <inertial pos="0 0 -0.045" mass="0.6" diaginertia="0.000977 0.001214 0.000845"/>
      <site name="mount" size="0.01" rgba="0.2 0.9 0.2 1" group="4"/>
      <site name="grasp" pos="0 0 -0.165" quat="0 1 0 0" size="0.006" rgba="0.9 0.2 0.2 1"
            group="4"/>
      <geom name="gripper_link_visual" class="visual" mesh="gripper_link" material="gripper_grey"/>
      <geom name="palm" class="collision" pos="0 0 -0.04" size="0.052 0.039 0.058"/>

      <body name="right_finger_link" gravcomp="1">
        <inertial pos="0.008658 0.019724 -0.149125" mass="0.107001"
                  diaginertia="0.000242 0.000236 0.000018"/>
        <joint name="right_finger" class="finger" axis="1 0 0"/>
        <geom name="right_finger_visual" class="visual" mesh="right_finger"
              material="finger_white"/>
        <!-- Recessed 2 mm behind the pad face so that only the pads touch the object. -->
        <geom name="right_finger_box" class="collision" pos="0.006 0.015 -0.1"
              size="0.004 0.015 0.01"/>
        <geom name="right_pad" class="pad" pos="0.005 0 -0.165"/>
      </body>

      <body name="left_finger_link" gravcomp="1">
        <inertial pos="-0.008658 -0.019724 -0.149125" mass="0.107001"
                  diaginertia="0.000242 0.000236 0.000018"/>
        <joint name="left_finger" class="finger" axis="-1 0 0"/>
        <geom name="left_finger_visual" class="visual" mesh="left_finger"
              material="finger_white"/>
        <geom name="left_finger_box" class="collision" pos="-0.006 -0.015 -0.1"
              size="0.004 0.015 0.01"/>
        <geom name="left_pad" class="pad" pos="-0.005 0 -0.165"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="left_finger_link" body2="right_finger_link"/>
    <!-- MuJoCo skips parent-child pairs only when the parent moves: state it for a fixed base. -->
    <exclude body1="gripper_link" body2="left_finger_link"/>
    <exclude body1="gripper_link" body2="right_finger_link"/>
  </contact>

  <actuator>
    <position name="left_finger" joint="left_finger" class="finger"/>
    <position name="right_finger" joint="right_finger" class="finger"/>
  </actuator>
</mujoco>
