<?xml version="1.0"?>
<!-- Test fixture: the UR5e arm of simpnet/robots/ur5e.urdf on a world link, with the extra
     fixed links of ur_description (base, ee_link) and a Robotiq-2F-like gripper of 13 links
     on fixed joints off tool0, as VAMP and MotionBenchMaker ship the UR5 + Robotiq
     (primitives instead of meshes). Every gripper link rides on wrist_3_link. -->
<robot name="ur5_robotiq">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.1"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.14"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159"/>
  </joint>
  <link name="upper_arm_link">
    <!-- shoulder housing around the shoulder-lift axis -->
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.2"/></geometry>
    </collision>
    <!-- upper-arm tube, shoulder to elbow -->
    <collision>
      <origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.425"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.14159"/>
  </joint>
  <link name="forearm_link">
    <!-- elbow housing -->
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
    <!-- forearm tube, elbow to wrist 1 -->
    <collision>
      <origin xyz="-0.1961 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.055" length="0.3922"/></geometry>
    </collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="wrist_1_link">
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="wrist_2_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="wrist_3_link">
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="flange_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>


  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="base"/>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <link name="ee_link">
    <collision>
      <origin xyz="-0.005 0 0" rpy="0 0 0"/>
      <geometry><box size="0.01 0.01 0.01"/></geometry>
    </collision>
  </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="robotiq_arg2f_base_link">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="robotiq_arg2f_base_joint" type="fixed">
    <parent link="tool0"/>
    <child link="robotiq_arg2f_base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="left_outer_knuckle">
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.012 0.01 0.02"/></geometry>
    </collision>
  </link>
  <joint name="left_outer_knuckle_joint" type="fixed">
    <parent link="robotiq_arg2f_base_link"/>
    <child link="left_outer_knuckle"/>
    <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
  </joint>
  <link name="left_outer_finger">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.012 0.008 0.03"/></geometry>
    </collision>
  </link>
  <joint name="left_outer_finger_joint" type="fixed">
    <parent link="left_outer_knuckle"/>
    <child link="left_outer_finger"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="left_inner_knuckle">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.01 0.008 0.03"/></geometry>
    </collision>
  </link>
  <joint name="left_inner_knuckle_joint" type="fixed">
    <parent link="robotiq_arg2f_base_link"/>
    <child link="left_inner_knuckle"/>
    <origin xyz="0 -0.015 0.06" rpy="0 0 0"/>
  </joint>
  <link name="left_inner_finger">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.016 0.008 0.03"/></geometry>
    </collision>
  </link>
  <joint name="left_inner_finger_joint" type="fixed">
    <parent link="left_outer_finger"/>
    <child link="left_inner_finger"/>
    <origin xyz="0 0.006 0.03" rpy="0 0 0"/>
  </joint>
  <link name="left_inner_finger_pad">
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.016 0.004 0.02"/></geometry>
    </collision>
  </link>
  <joint name="left_inner_finger_pad_joint" type="fixed">
    <parent link="left_inner_finger"/>
    <child link="left_inner_finger_pad"/>
    <origin xyz="0 0.006 0.03" rpy="0 0 0"/>
  </joint>
  <link name="left_finger_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
  </link>
  <joint name="left_finger_tip_joint" type="fixed">
    <parent link="left_inner_finger_pad"/>
    <child link="left_finger_tip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="right_outer_knuckle">
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.012 0.01 0.02"/></geometry>
    </collision>
  </link>
  <joint name="right_outer_knuckle_joint" type="fixed">
    <parent link="robotiq_arg2f_base_link"/>
    <child link="right_outer_knuckle"/>
    <origin xyz="0 0.03 0.06" rpy="0 0 0"/>
  </joint>
  <link name="right_outer_finger">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.012 0.008 0.03"/></geometry>
    </collision>
  </link>
  <joint name="right_outer_finger_joint" type="fixed">
    <parent link="right_outer_knuckle"/>
    <child link="right_outer_finger"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="right_inner_knuckle">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.01 0.008 0.03"/></geometry>
    </collision>
  </link>
  <joint name="right_inner_knuckle_joint" type="fixed">
    <parent link="robotiq_arg2f_base_link"/>
    <child link="right_inner_knuckle"/>
    <origin xyz="0 0.015 0.06" rpy="0 0 0"/>
  </joint>
  <link name="right_inner_finger">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.016 0.008 0.03"/></geometry>
    </collision>
  </link>
  <joint name="right_inner_finger_joint" type="fixed">
    <parent link="right_outer_finger"/>
    <child link="right_inner_finger"/>
    <origin xyz="0 -0.006 0.03" rpy="0 0 0"/>
  </joint>
  <link name="right_inner_finger_pad">
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.016 0.004 0.02"/></geometry>
    </collision>
  </link>
  <joint name="right_inner_finger_pad_joint" type="fixed">
    <parent link="right_inner_finger"/>
    <child link="right_inner_finger_pad"/>
    <origin xyz="0 -0.006 0.03" rpy="0 0 0"/>
  </joint>
  <link name="right_finger_tip">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.006"/></geometry>
    </collision>
  </link>
  <joint name="right_finger_tip_joint" type="fixed">
    <parent link="right_inner_finger_pad"/>
    <child link="right_finger_tip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
</robot>
