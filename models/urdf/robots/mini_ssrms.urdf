<?xml version="1.0"?>
<!-- The mini-SSRMS arm of the paper's system (docs/system.md) on a fixed base: standard DH
     A_f = Rot_z(theta_f) Trans_z(d_f) Trans_x(a_f) Rot_x(alpha_f). Link f is fixed in DH frame f-1
     rotated by theta_f (the URDF link of joint f); its joint origin is the fixed part
     Trans_z(d) Trans_x(a) Rot_x(alpha) of row f-1. Each link is a uniform box on the segment its
     row adds, centre of mass at the segment's midpoint. "base" is DH frame 0; "end_effector" is
     DH frame 7. Effort limits: 300 N m (joints 1-4), 100 N m (joints 5-7). -->
<robot name="mini_ssrms">
  <link name="base"/>
  <joint name="shoulder_roll" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="300"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001666666666666667" ixy="0" ixz="0" iyy="0.001666666666666667" iyz="0" izz="0.001666666666666667"/>
    </inertial>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="300"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001666666666666667" ixy="0" ixz="0" iyy="0.001666666666666667" iyz="0" izz="0.001666666666666667"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="300"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.005000000000000001" ixy="0" ixz="0" iyy="0.2525" iyz="0" izz="0.2525"/>
    </inertial>
  </link>
  <joint name="elbow_pitch" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="300"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.008333333333333335" ixy="0" ixz="0" iyy="0.42083333333333334" iyz="0" izz="0.42083333333333334"/>
    </inertial>
  </link>
  <joint name="wrist_pitch" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="100"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.005000000000000001" ixy="0" ixz="0" iyy="0.005000000000000001" iyz="0" izz="0.005000000000000001"/>
    </inertial>
  </link>
  <joint name="wrist_yaw" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="100"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001666666666666667" ixy="0" ixz="0" iyy="0.001666666666666667" iyz="0" izz="0.001666666666666667"/>
    </inertial>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="2" effort="100"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.2525" ixy="0" ixz="0" iyy="0.2525" iyz="0" izz="0.005000000000000001"/>
    </inertial>
  </link>
  <joint name="end_effector_mount" type="fixed">
    <parent link="link7"/>
    <child link="end_effector"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
  </joint>
  <link name="end_effector"/>
</robot>
