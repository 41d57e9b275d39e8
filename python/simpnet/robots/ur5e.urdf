<?xml version="1.0"?>
<!--
  UR5e for SIMPNet, written by the project from Universal Robots' published DH parameters:
    a = [0, -0.425, -0.3922, 0, 0, 0] m, d = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996] m,
    alpha = [pi/2, 0, 0, pi/2, -pi/2, 0].
  The standard DH product Rz(q1) Tz(d1) Tx(a1) Rx(alpha1) ... is regrouped per joint: joint 1's
  origin is Tz(d1); joint i > 1 has origin Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i), i.e.
  xyz = (a_{i-1}, -sin(alpha_{i-1}) d_i, cos(alpha_{i-1}) d_i), rpy = (alpha_{i-1}, 0, 0);
  tool0 adds Tx(a6) Rx(alpha6) = identity, so it sits at the tool flange and FK(tool0) equals
  the DH forward kinematics exactly. Each link frame has z along its joint's axis.
  Collision geometry: cylinders sized to the real arm (the upper-arm tube sits 0.138 m along the
  shoulder axis, the forearm tube 0.007 m, as on the real arm).
  Joint limits are the physical +-2pi; planning bounds default to [-pi, pi].
-->
<robot name="ur5e">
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
</robot>
