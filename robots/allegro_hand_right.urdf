<?xml version="1.0"?>
<!-- Wonik Robotics Allegro Hand v4, right hand, 16 DOF: index 0-3, middle 4-7, ring 8-11, thumb 12-15.
     Part of hudor. Kinematic numbers are the vendors' (see robots/README.md for every source);
     angles that are exact multiples of a degree are written at full double precision.
     Units: m, rad, rad/s, N m, kg, kg m^2. Collision geometry: boxes, cylinders, spheres only.
     The joint order of this file is the q order of the generated model. -->
<robot name="allegro_hand_right">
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
