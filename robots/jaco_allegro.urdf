<?xml version="1.0"?>
<!-- HuDOR's robot: Kinova JACO2 j2n6s300 arm with an Allegro Hand v4 (right) on link 6, 22 DOF: arm joints 1-6, then Allegro joints 0-15.
     Part of hudor. Kinematic numbers are the vendors' (see robots/README.md for every source);
     angles that are exact multiples of a degree are written at full double precision.
     Units: m, rad, rad/s, N m, kg, kg m^2. Collision geometry: boxes, cylinders, spheres only.
     The joint order of this file is the q order of the generated model. -->
<robot name="jaco_allegro">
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
    <collision>
      <origin xyz="0 0 -0.0225"/>
      <geometry>
        <cylinder radius="0.0343" length="0.045"/>
      </geometry>
    </collision>
  </link>
  <link name="j2n6s300_end_effector"/>
  <link name="allegro_mount">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>
  <link name="allegro_palm">
    <inertial>
      <origin xyz="-0.0093 0 -0.0475"/>
      <mass value="0.4154"/>
      <inertia ixx="0.0007544356333333333" ixy="0" ixz="0" iyy="0.00037003970466666666" iyz="0" izz="0.0004996445046666667"/>
    </inertial>
    <collision>
      <origin xyz="-0.0093 0 -0.0475"/>
      <geometry>
        <box size="0.0408 0.1130 0.095"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_0">
    <inertial>
      <origin xyz="0 0 0.0082"/>
      <mass value="0.0119"/>
      <inertia ixx="1.0166665833333332e-06" ixy="0" ixz="0" iyy="6.476773333333335e-07" iyz="0" izz="1.1309065833333334e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0082"/>
      <geometry>
        <box size="0.0196 0.0275 0.0164"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_1">
    <inertial>
      <origin xyz="0 0 0.027"/>
      <mass value="0.065"/>
      <inertia ixx="1.9891354166666666e-05" ixy="0" ixz="0" iyy="1.7875866666666666e-05" iyz="0" izz="6.177220833333333e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.027"/>
      <geometry>
        <box size="0.0196 0.0275 0.054"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_2">
    <inertial>
      <origin xyz="0 0 0.0192"/>
      <mass value="0.0355"/>
      <inertia ixx="6.599479583333332e-06" ixy="0" ixz="0" iyy="5.498713333333332e-06" iyz="0" izz="3.3737129166666664e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0192"/>
      <geometry>
        <box size="0.0196 0.0275 0.0384"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_3">
    <inertial>
      <origin xyz="0 0 0.01335"/>
      <mass value="0.0096"/>
      <inertia ixx="1.175312e-06" ixy="0" ixz="0" iyy="8.776399999999999e-07" iyz="0" izz="9.123279999999999e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01335"/>
      <geometry>
        <box size="0.0196 0.0275 0.0267"/>
      </geometry>
    </collision>
  </link>
  <link name="index_tip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.0168"/>
      <inertia ixx="9.68e-07" ixy="0" ixz="0" iyy="9.68e-07" iyz="0" izz="9.68e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.012"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_4">
    <inertial>
      <origin xyz="0 0 0.0082"/>
      <mass value="0.0119"/>
      <inertia ixx="1.0166665833333332e-06" ixy="0" ixz="0" iyy="6.476773333333335e-07" iyz="0" izz="1.1309065833333334e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0082"/>
      <geometry>
        <box size="0.0196 0.0275 0.0164"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_5">
    <inertial>
      <origin xyz="0 0 0.027"/>
      <mass value="0.065"/>
      <inertia ixx="1.9891354166666666e-05" ixy="0" ixz="0" iyy="1.7875866666666666e-05" iyz="0" izz="6.177220833333333e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.027"/>
      <geometry>
        <box size="0.0196 0.0275 0.054"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_6">
    <inertial>
      <origin xyz="0 0 0.0192"/>
      <mass value="0.0355"/>
      <inertia ixx="6.599479583333332e-06" ixy="0" ixz="0" iyy="5.498713333333332e-06" iyz="0" izz="3.3737129166666664e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0192"/>
      <geometry>
        <box size="0.0196 0.0275 0.0384"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_7">
    <inertial>
      <origin xyz="0 0 0.01335"/>
      <mass value="0.0096"/>
      <inertia ixx="1.175312e-06" ixy="0" ixz="0" iyy="8.776399999999999e-07" iyz="0" izz="9.123279999999999e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01335"/>
      <geometry>
        <box size="0.0196 0.0275 0.0267"/>
      </geometry>
    </collision>
  </link>
  <link name="middle_tip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.0168"/>
      <inertia ixx="9.68e-07" ixy="0" ixz="0" iyy="9.68e-07" iyz="0" izz="9.68e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.012"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_8">
    <inertial>
      <origin xyz="0 0 0.0082"/>
      <mass value="0.0119"/>
      <inertia ixx="1.0166665833333332e-06" ixy="0" ixz="0" iyy="6.476773333333335e-07" iyz="0" izz="1.1309065833333334e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0082"/>
      <geometry>
        <box size="0.0196 0.0275 0.0164"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_9">
    <inertial>
      <origin xyz="0 0 0.027"/>
      <mass value="0.065"/>
      <inertia ixx="1.9891354166666666e-05" ixy="0" ixz="0" iyy="1.7875866666666666e-05" iyz="0" izz="6.177220833333333e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.027"/>
      <geometry>
        <box size="0.0196 0.0275 0.054"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_10">
    <inertial>
      <origin xyz="0 0 0.0192"/>
      <mass value="0.0355"/>
      <inertia ixx="6.599479583333332e-06" ixy="0" ixz="0" iyy="5.498713333333332e-06" iyz="0" izz="3.3737129166666664e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0192"/>
      <geometry>
        <box size="0.0196 0.0275 0.0384"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_11">
    <inertial>
      <origin xyz="0 0 0.01335"/>
      <mass value="0.0096"/>
      <inertia ixx="1.175312e-06" ixy="0" ixz="0" iyy="8.776399999999999e-07" iyz="0" izz="9.123279999999999e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01335"/>
      <geometry>
        <box size="0.0196 0.0275 0.0267"/>
      </geometry>
    </collision>
  </link>
  <link name="ring_tip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.0168"/>
      <inertia ixx="9.68e-07" ixy="0" ixz="0" iyy="9.68e-07" iyz="0" izz="9.68e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.012"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_12">
    <inertial>
      <origin xyz="-0.0179 0.009 0.0145"/>
      <mass value="0.0176"/>
      <inertia ixx="4.7318333333333336e-06" ixy="0" ixz="0" iyy="4.916105333333333e-06" iyz="0" izz="3.5752053333333336e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0179 0.009 0.0145"/>
      <geometry>
        <box size="0.0358 0.034 0.0455"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_13">
    <inertial>
      <origin xyz="0 0 0.00885"/>
      <mass value="0.0119"/>
      <inertia ixx="1.0606271666666667e-06" ixy="0" ixz="0" iyy="6.916379166666668e-07" iyz="0" izz="1.1309065833333334e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.00885"/>
      <geometry>
        <box size="0.0196 0.0275 0.0177"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_14">
    <inertial>
      <origin xyz="0 0 0.0257"/>
      <mass value="0.038"/>
      <inertia ixx="1.0760998333333333e-05" ixy="0" ixz="0" iyy="9.582713333333334e-06" iyz="0" izz="3.611298333333333e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0257"/>
      <geometry>
        <box size="0.0196 0.0275 0.0514"/>
      </geometry>
    </collision>
  </link>
  <link name="allegro_link_15">
    <inertial>
      <origin xyz="0 0 0.02115"/>
      <mass value="0.0388"/>
      <inertia ixx="8.230579333333333e-06" ixy="0" ixz="0" iyy="7.027488333333333e-06" iyz="0" izz="3.687325666666666e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02115"/>
      <geometry>
        <box size="0.0196 0.0275 0.0423"/>
      </geometry>
    </collision>
  </link>
  <link name="thumb_tip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.0168"/>
      <inertia ixx="9.68e-07" ixy="0" ixz="0" iyy="9.68e-07" iyz="0" izz="9.68e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.012"/>
      </geometry>
    </collision>
  </link>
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
  <!-- HuDOR's mount, with its 3.14 written as pi: Rx(pi), 0.04 m down link_6's z -->
  <joint name="allegro_mount_joint" type="fixed">
    <parent link="j2n6s300_link_6"/>
    <child link="allegro_mount"/>
    <origin xyz="0 0 -0.04" rpy="0 3.141592653589793 3.141592653589793"/>
  </joint>
  <!-- palm origin (finger-base plane) 0.1 m beyond the mount, HuDOR's 1.57 written as pi/2 -->
  <joint name="allegro_palm_joint" type="fixed">
    <parent link="allegro_mount"/>
    <child link="allegro_palm"/>
    <origin xyz="0 0.02 0.1" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="allegro_joint_0" type="revolute">
    <parent link="allegro_palm"/>
    <child link="allegro_link_0"/>
    <origin xyz="0 0.0435 -0.001542" rpy="-0.08726646259971647 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" velocity="7" effort="15"/>
    <dynamics damping="3" friction="10"/>
  </joint>
  <joint name="allegro_joint_1" type="revolute">
    <parent link="allegro_link_0"/>
    <child link="allegro_link_1"/>
    <origin xyz="0 0 0.0164"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" velocity="7" effort="15"/>
    <dynamics damping="3" friction="5"/>
  </joint>
  <joint name="allegro_joint_2" type="revolute">
    <parent link="allegro_link_1"/>
    <child link="allegro_link_2"/>
    <origin xyz="0 0 0.054"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" velocity="7" effort="15"/>
    <dynamics damping="8" friction="10"/>
  </joint>
  <joint name="allegro_joint_3" type="revolute">
    <parent link="allegro_link_2"/>
    <child link="allegro_link_3"/>
    <origin xyz="0 0 0.0384"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" velocity="7" effort="15"/>
    <dynamics damping="10" friction="12"/>
  </joint>
  <!-- index fingertip: the centre of the r = 0.012 m tip sphere -->
  <joint name="allegro_joint_index_tip" type="fixed">
    <parent link="allegro_link_3"/>
    <child link="index_tip"/>
    <origin xyz="0 0 0.0267"/>
  </joint>
  <joint name="allegro_joint_4" type="revolute">
    <parent link="allegro_palm"/>
    <child link="allegro_link_4"/>
    <origin xyz="0 0 0.0007"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" velocity="7" effort="15"/>
    <dynamics damping="3" friction="10"/>
  </joint>
  <joint name="allegro_joint_5" type="revolute">
    <parent link="allegro_link_4"/>
    <child link="allegro_link_5"/>
    <origin xyz="0 0 0.0164"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" velocity="7" effort="15"/>
    <dynamics damping="3" friction="5"/>
  </joint>
  <joint name="allegro_joint_6" type="revolute">
    <parent link="allegro_link_5"/>
    <child link="allegro_link_6"/>
    <origin xyz="0 0 0.054"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" velocity="7" effort="15"/>
    <dynamics damping="8" friction="10"/>
  </joint>
  <joint name="allegro_joint_7" type="revolute">
    <parent link="allegro_link_6"/>
    <child link="allegro_link_7"/>
    <origin xyz="0 0 0.0384"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" velocity="7" effort="15"/>
    <dynamics damping="10" friction="12"/>
  </joint>
  <!-- middle fingertip: the centre of the r = 0.012 m tip sphere -->
  <joint name="allegro_joint_middle_tip" type="fixed">
    <parent link="allegro_link_7"/>
    <child link="middle_tip"/>
    <origin xyz="0 0 0.0267"/>
  </joint>
  <joint name="allegro_joint_8" type="revolute">
    <parent link="allegro_palm"/>
    <child link="allegro_link_8"/>
    <origin xyz="0 -0.0435 -0.001542" rpy="0.08726646259971647 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" velocity="7" effort="15"/>
    <dynamics damping="3" friction="10"/>
  </joint>
  <joint name="allegro_joint_9" type="revolute">
    <parent link="allegro_link_8"/>
    <child link="allegro_link_9"/>
    <origin xyz="0 0 0.0164"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" velocity="7" effort="15"/>
    <dynamics damping="3" friction="5"/>
  </joint>
  <joint name="allegro_joint_10" type="revolute">
    <parent link="allegro_link_9"/>
    <child link="allegro_link_10"/>
    <origin xyz="0 0 0.054"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" velocity="7" effort="15"/>
    <dynamics damping="8" friction="10"/>
  </joint>
  <joint name="allegro_joint_11" type="revolute">
    <parent link="allegro_link_10"/>
    <child link="allegro_link_11"/>
    <origin xyz="0 0 0.0384"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" velocity="7" effort="15"/>
    <dynamics damping="10" friction="12"/>
  </joint>
  <!-- ring fingertip: the centre of the r = 0.012 m tip sphere -->
  <joint name="allegro_joint_ring_tip" type="fixed">
    <parent link="allegro_link_11"/>
    <child link="ring_tip"/>
    <origin xyz="0 0 0.0267"/>
  </joint>
  <joint name="allegro_joint_12" type="revolute">
    <parent link="allegro_palm"/>
    <child link="allegro_link_12"/>
    <origin xyz="-0.0182 0.019333 -0.045987" rpy="0 -1.6580627893946132 -1.5707963267948966"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.263" upper="1.396" velocity="7" effort="15"/>
    <dynamics damping="3" friction="10"/>
  </joint>
  <joint name="allegro_joint_13" type="revolute">
    <parent link="allegro_link_12"/>
    <child link="allegro_link_13"/>
    <origin xyz="-0.027 0.005 0.0399"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.105" upper="1.163" velocity="7" effort="15"/>
    <dynamics damping="3" friction="5"/>
  </joint>
  <joint name="allegro_joint_14" type="revolute">
    <parent link="allegro_link_13"/>
    <child link="allegro_link_14"/>
    <origin xyz="0 0 0.0177"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.189" upper="1.644" velocity="7" effort="15"/>
    <dynamics damping="3" friction="10"/>
  </joint>
  <joint name="allegro_joint_15" type="revolute">
    <parent link="allegro_link_14"/>
    <child link="allegro_link_15"/>
    <origin xyz="0 0 0.0514"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.162" upper="1.719" velocity="7" effort="15"/>
    <dynamics damping="3" friction="12"/>
  </joint>
  <!-- thumb fingertip: the centre of the r = 0.012 m tip sphere -->
  <joint name="allegro_joint_thumb_tip" type="fixed">
    <parent link="allegro_link_15"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0 0.0423"/>
  </joint>
</robot>
