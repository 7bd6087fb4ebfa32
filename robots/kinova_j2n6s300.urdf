<?xml version="1.0"?>
<!-- Kinova JACO2 j2n6s300 arm (6 DOF, non-spherical 60 deg wrist) to Kinova's tool frame, without the gripper fingers.
     Part of hudor. Kinematic numbers are the vendors' (see robots/README.md for every source);
     angles that are exact multiples of a degree are written at full double precision.
     Units: m, rad, rad/s, N m, kg, kg m^2. Collision geometry: boxes, cylinders, spheres only.
     The joint order of this file is the q order of the generated model. -->
<robot name="kinova_j2n6s300">
  <link name="j2n6s300_link_base">
    <inertial>
      <origin xyz="0 0 0.1255"/>
      <mass value="0.46784"/>
      <inertia ixx="0.000951270861568" ixy="0" ixz="0" iyy="0.000951270861568" iyz="0" izz="0.00037427200000000004"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.078375"/>
      <geometry>
        <cylinder radius="0.04" length="0.15675"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_link_1">
    <inertial>
      <origin xyz="0 -0.002 -0.0605"/>
      <mass value="0.7477"/>
      <inertia ixx="0.0015203172520400004" ixy="0" ixz="0" iyy="0.0015203172520400004" iyz="0" izz="0.00059816"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.059375"/>
      <geometry>
        <cylinder radius="0.04" length="0.11875"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_link_2">
    <inertial>
      <origin xyz="0 -0.2065 -0.01"/>
      <mass value="0.99"/>
      <inertia ixx="0.010502207990999999" ixy="0" ixz="0" iyy="0.0007920000000000001" iyz="0" izz="0.010502207990999999"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.205 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.41"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_link_3">
    <inertial>
      <origin xyz="0 0.081 -0.0086"/>
      <mass value="0.6763"/>
      <inertia ixx="0.0014202243190800001" ixy="0" ixz="0" iyy="0.000304335" iyz="0" izz="0.0014202243190800001"/>
    </inertial>
    <collision>
      <origin xyz="0 0.10365 -0.0057" rpy="-1.6257337548311352 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.207613"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_link_4">
    <inertial>
      <origin xyz="0 -0.037 -0.0642"/>
      <mass value="0.426367"/>
      <inertia ixx="7.734969059999999e-05" ixy="0" ixz="0" iyy="7.734969059999999e-05" iyz="0" izz="0.0001428"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.018515 -0.03207" rpy="2.6180084509137136 0 0"/>
      <geometry>
        <cylinder radius="0.0259" length="0.074062"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_link_5">
    <inertial>
      <origin xyz="0 -0.037 -0.0642"/>
      <mass value="0.426367"/>
      <inertia ixx="7.734969059999999e-05" ixy="0" ixz="0" iyy="7.734969059999999e-05" iyz="0" izz="0.0001428"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.018515 -0.03207" rpy="2.6180084509137136 0 0"/>
      <geometry>
        <cylinder radius="0.0259" length="0.074062"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_link_6">
    <inertial>
      <origin xyz="0 0 -0.06"/>
      <mass value="0.99"/>
      <inertia ixx="0.00034532361869999995" ixy="0" ixz="0" iyy="0.00034532361869999995" iyz="0" izz="0.0005815999999999999"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.06"/>
      <geometry>
        <cylinder radius="0.0343" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_end_effector"/>
  <joint name="j2n6s300_joint_1" type="continuous">
    <parent link="j2n6s300_link_base"/>
    <child link="j2n6s300_link_1"/>
    <origin xyz="0 0 0.15675" rpy="0 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.6283185307179586" effort="40"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="j2n6s300_joint_2" type="revolute">
    <parent link="j2n6s300_link_1"/>
    <child link="j2n6s300_link_2"/>
    <origin xyz="0 0.0016 -0.11875" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8203047484373349" upper="5.462880558742252" velocity="0.6283185307179586" effort="80"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="j2n6s300_joint_3" type="revolute">
    <parent link="j2n6s300_link_2"/>
    <child link="j2n6s300_link_3"/>
    <origin xyz="0 -0.41 0" rpy="0 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.33161255787892263" upper="5.951572749300664" velocity="0.6283185307179586" effort="40"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="j2n6s300_joint_4" type="continuous">
    <parent link="j2n6s300_link_3"/>
    <child link="j2n6s300_link_4"/>
    <origin xyz="0 0.2073 -0.0114" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.8377580409572781" effort="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="j2n6s300_joint_5" type="continuous">
    <parent link="j2n6s300_link_4"/>
    <child link="j2n6s300_link_5"/>
    <origin xyz="0 -0.03703 -0.06414" rpy="1.0471975511965976 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.8377580409572781" effort="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="j2n6s300_joint_6" type="continuous">
    <parent link="j2n6s300_link_5"/>
    <child link="j2n6s300_link_6"/>
    <origin xyz="0 -0.03703 -0.06414" rpy="1.0471975511965976 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.8377580409572781" effort="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <!-- Kinova's tool frame (the frame of the Kinova Cartesian pose) -->
  <joint name="j2n6s300_joint_end_effector" type="fixed">
    <parent link="j2n6s300_link_6"/>
    <child link="j2n6s300_end_effector"/>
    <origin xyz="0 0 -0.16" rpy="3.141592653589793 0 1.5707963267948966"/>
  </joint>
</robot>
