<?xml version="1.0"?>
<!-- A test robot with every supported feature: a branched tree, revolute, continuous and
     prismatic joints about and along axes in arbitrary directions (given unnormalised), joint
     origins and inertial frames with rotations, full inertia tensors, fixed joints whose links
     are merged into the moving link that carries them, a link welded to the world, damping. -->
<robot name="branched">
  <link name="world_link"/>
  <joint name="pedestal_mount" type="fixed">
    <parent link="world_link"/>
    <child link="pedestal"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.2"/>
  </joint>
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="tilted" type="revolute">
    <parent link="pedestal"/>
    <child link="trunk"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0.3 -0.2 0.5"/>
    <axis xyz="1 2 2"/>
    <limit lower="-2" upper="2" velocity="4" effort="40"/>
    <dynamics damping="0.2"/>
  </joint>
  <link name="trunk">
    <inertial>
      <origin xyz="0.1 0.05 0.2" rpy="0.4 0.1 -0.3"/>
      <mass value="2.5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="slider" type="prismatic">
    <parent link="trunk"/>
    <child link="carriage"/>
    <origin xyz="0.2 0 0.4" rpy="0 0.7 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-0.3" upper="0.3" velocity="1" effort="100"/>
    <dynamics damping="1.5"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0.02 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="spinner" type="continuous">
    <parent link="trunk"/>
    <child link="rotor"/>
    <origin xyz="-0.1 0.2 0.3" rpy="1.2 0 0.4"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="rotor">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0.0005" izz="0.003"/>
    </inertial>
  </link>
  <joint name="rotor_weight_mount" type="fixed">
    <parent link="rotor"/>
    <child link="rotor_weight"/>
    <origin xyz="0.2 0.05 0" rpy="0.5 0.5 0"/>
  </joint>
  <link name="rotor_weight">
    <inertial>
      <origin xyz="0 0.03 0.01" rpy="0.2 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0" iyy="0.0012" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="rotor_weight"/>
    <child link="hand"/>
    <origin xyz="0.1 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0.5"/>
    <limit lower="-1.5" upper="1.5" velocity="5" effort="10"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
</robot>
