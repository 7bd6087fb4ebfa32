<?xml version="1.0"?>
<!-- A robot written for the codegen tests: prismatic, continuous, fixed and mimic joints, axes off the
     coordinate axes (and not unit length), several tips, and joint elements out of tree order. -->
<robot name="codegen_test_robot">
  <link name="base">
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0.5"/>
      <geometry><box size="0.2 0.3 0.05"/></geometry>
    </collision>
  </link>
  <link name="plate"/>
  <link name="carriage"/>
  <link name="rotor"/>
  <link name="upper"/>
  <link name="link_a">
    <collision>
      <origin xyz="0 0 0.025"/>
      <geometry><cylinder radius="0.01" length="0.05"/></geometry>
    </collision>
  </link>
  <link name="tip_a">
    <collision>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <link name="link_b"/>
  <link name="tip_b"/>
  <link name="slider_c"/>
  <link name="tip_c"/>
  <link name="h1"/>
  <link name="h2"/>
  <link name="hand_tip"/>

  <joint name="elbow" type="revolute">
    <parent link="rotor"/>
    <child link="upper"/>
    <origin xyz="0.05 -0.02 0.3" rpy="0.4 0 -0.7"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="2.0" effort="10" velocity="2"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="base"/>
    <child link="plate"/>
    <origin xyz="0.1 0.2 0.05" rpy="0.1 -0.2 0.3"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="plate"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="1 2 2"/>
    <limit lower="-0.1" upper="0.3" effort="100" velocity="0.5"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="carriage"/>
    <child link="rotor"/>
    <origin xyz="0.02 0 0.15" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0.3 -0.5 0.8"/>
    <limit effort="5" velocity="3"/>
  </joint>
  <joint name="finger_a" type="revolute">
    <parent link="upper"/>
    <child link="link_a"/>
    <origin xyz="0 0.03 0.2"/>
    <axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="1.5" effort="1" velocity="4"/>
  </joint>
  <joint name="tip_a_joint" type="fixed">
    <parent link="link_a"/>
    <child link="tip_a"/>
    <origin xyz="0 0 0.05"/>
  </joint>
  <joint name="finger_b" type="revolute">
    <parent link="upper"/>
    <child link="link_b"/>
    <origin xyz="0 -0.03 0.2" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2" upper="2" effort="1" velocity="4"/>
    <mimic joint="finger_a" multiplier="-1.5" offset="0.2"/>
  </joint>
  <joint name="tip_b_joint" type="fixed">
    <parent link="link_b"/>
    <child link="tip_b"/>
    <origin xyz="0.04 0.01 0.03"/>
  </joint>
  <joint name="wrist_slide" type="prismatic">
    <parent link="rotor"/>
    <child link="slider_c"/>
    <origin xyz="0 0.05 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="slide" multiplier="2" offset="0.01"/>
  </joint>
  <joint name="tip_c_joint" type="fixed">
    <parent link="slider_c"/>
    <child link="tip_c"/>
    <origin xyz="0.01 0.02 0.03" rpy="0.5 0.6 0.7"/>
  </joint>
  <!-- A planar branch with a mimic joint, simple enough to compute by hand:
       tip = (cos a + cos b, sin a + sin b, 0) with a = q, b = a + (2 q + 0.5). -->
  <joint name="hand_joint_1" type="revolute">
    <parent link="base"/>
    <child link="h1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="hand_joint_2" type="revolute">
    <parent link="h1"/>
    <child link="h2"/>
    <origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-10" upper="10" effort="1" velocity="1"/>
    <mimic joint="hand_joint_1" multiplier="2" offset="0.5"/>
  </joint>
  <joint name="hand_tip_joint" type="fixed">
    <parent link="h2"/>
    <child link="hand_tip"/>
    <origin xyz="1 0 0"/>
  </joint>
</robot>
