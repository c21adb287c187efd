<!--
  Franka Emika Panda hand (Franka Hand), graspsim's own MJCF. Kinematics, masses and the
  finger coupling follow google-deepmind/mujoco_menagerie franka_emika_panda/hand.xml (fingers
  0.0584 m from the flange, 0..0.04 m slides coupled by an equality, one actuator on a tendon
  that splits its force between them); the force limit is the Franka datasheet's 70 N
  continuous per finger. Visual meshes from the robosuite 1.5.2 wheel (see NOTICE).

  Frames (all in panda_hand, the flange frame; site "mount" marks it):
    - fingers hang along -z; the right finger sits on +x and opens along +x, the left one
      on -x and opens along -x; finger position q in 0..0.04 m, pad gap = 2 q (80 mm open);
    - pad boxes (half-sizes 0.004 0.0085 0.0085) centred at z = -0.1029 (menagerie's fingertip
      pad, 0.0445 m down the finger), inner faces at x = +-q;
    - site "grasp" = grasp frame: origin midway between the pad centres (0 0 -0.1029),
      +z approach (= -z of panda_hand), +x closing direction (left finger to right finger),
      y = z x x: a half turn about x, quat (w x y z) 0 1 0 0.
  The meshes are in Franka's hand frame (fingers along its y, hanging along its +z): a half
  turn about (1 1 0)/sqrt2, quat 0 0.7071068 0.7071068 0, brings them into panda_hand.
  Actuator: one position servo "fingers" on tendon "split" (the mean finger position),
  ctrl 0.04 = fully open, -0.01 = closed (a target 1 cm past the closed stop, so that the servo
  squeezes at its force limit on any width, as the hand's force-controlled grasp does).
  Collision geoms are primitives only (group 3); meshes are visual only (group 2).
-->
<mujoco model="gripper">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <asset>
    <material name="hand_white" rgba="0.9 0.92 0.93 1" specular="0.5" shininess="0.25"/>
    <material name="finger_grey" rgba="0.5 0.5 0.5 1" specular="0.5" shininess="0.25"/>
    <mesh name="hand" file="hand.stl"/>
    <mesh name="finger" file="finger.stl"/>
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
          <geom size="0.004 0.0085 0.0085" rgba="0.9 0.4 0.4 0.5"/>
        </default>
      </default>
      <default class="finger">
        <!-- Damping 350 N s/m: with 70 N a finger closes at most 0.2 m/s (the TIAGo's pace;
             the real hand's slower pace would not close within a trial's 0.5 s close phase).
             Armature 1 kg (robosuite's figure; the motor and rack reflected to a finger): with
             menagerie's 0.1 the implicit damping makes the squeeze chatter on a rigid part
             (damping x timestep / inertia must stay under about 1: 0.69 here). -->
        <joint type="slide" range="0 0.04" damping="350" armature="1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="panda_hand" childclass="gripper" gravcomp="1">
      <inertial pos="0 0 -0.03" mass="0.73" diaginertia="0.0025 0.001 0.0017"/>
      <site name="mount" size="0.01" rgba="0.2 0.9 0.2 1" group="4"/>
      <site name="grasp" pos="0 0 -0.1029" quat="0 1 0 0" size="0.006" rgba="0.9 0.2 0.2 1"
            group="4"/>
      <geom name="hand_visual" class="visual" mesh="hand" material="hand_white"
            quat="0 0.7071068 0.7071068 0"/>
      <!-- The housing, 204 x 63 mm, and its narrower front (the palm) the fingers leave. -->
      <geom name="housing" class="collision" pos="0 0 -0.007" size="0.102 0.031 0.033"/>
      <geom name="palm" class="collision" pos="0 0 -0.053" size="0.1 0.019 0.013"/>

      <body name="right_finger_link" pos="0 0 -0.0584" gravcomp="1">
        <inertial pos="0 0 -0.025" mass="0.015" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
        <joint name="right_finger" class="finger" axis="1 0 0"/>
        <geom name="right_finger_visual" class="visual" mesh="finger" material="finger_grey"
              quat="0 0.7071068 0.7071068 0"/>
        <!-- Recessed 2 mm behind the pad face so that only the pads touch the object. -->
        <geom name="right_finger_box" class="collision" pos="0.011 0 -0.018"
              size="0.009 0.0105 0.018"/>
        <geom name="right_pad" class="pad" pos="0.004 0 -0.0445"/>
      </body>

      <body name="left_finger_link" pos="0 0 -0.0584" gravcomp="1">
        <inertial pos="0 0 -0.025" mass="0.015" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
        <joint name="left_finger" class="finger" axis="-1 0 0"/>
        <geom name="left_finger_visual" class="visual" mesh="finger" material="finger_grey"
              quat="0 0.7071068 -0.7071068 0"/>
        <geom name="left_finger_box" class="collision" pos="-0.011 0 -0.018"
              size="0.009 0.0105 0.018"/>
        <geom name="left_pad" class="pad" pos="-0.004 0 -0.0445"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="left_finger_link" body2="right_finger_link"/>
    <!-- MuJoCo skips parent-child pairs only when the parent moves: state it for a fixed base. -->
    <exclude body1="panda_hand" body2="left_finger_link"/>
    <exclude body1="panda_hand" body2="right_finger_link"/>
  </contact>

  <tendon>
    <!-- The mean finger position: the servo's force splits equally between the fingers. -->
    <fixed name="split">
      <joint joint="left_finger" coef="0.5"/>
      <joint joint="right_finger" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <!-- The hand's rack couples the fingers (menagerie's equality, its solver parameters). -->
    <joint joint1="left_finger" joint2="right_finger" solimp="0.95 0.99 0.001" solref="0.005 1"/>
  </equality>

  <actuator>
    <!-- Force limit 140 N on the tendon: 70 N a finger. kp 20000 N/m (10000 N/m a finger, the
         TIAGo's stiffness), kv 20. -->
    <position name="fingers" tendon="split" kp="20000" kv="20" forcerange="-140 140"
              ctrlrange="-0.01 0.04"/>
  </actuator>
</mujoco>
