<?xml version="1.0"?>
<!-- A test arm with nothing lined up: joint origins offset along every axis
     and rotated, tilted axes, mixed prismatic/revolute/continuous joints,
     rotated inertial frames with full tensors, and fixed joints in the
     middle and at the tip (merged by both mmgen and Pinocchio). -->
<robot name="rpr-arm">
  <link name="base"/>
  <link name="slider">
    <inertial>
      <origin xyz="0.03 -0.02 0.05" rpy="0.2 -0.1 0.3"/>
      <mass value="3.2"/>
      <inertia ixx="0.021" ixy="0.002" ixz="-0.001" iyy="0.025" iyz="0.0015" izz="0.018"/>
    </inertial>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0.12 0.01 -0.03" rpy="0.0 0.4 0.0"/>
      <mass value="2.1"/>
      <inertia ixx="0.004" ixy="0.0003" ixz="0.0007" iyy="0.031" iyz="-0.0002" izz="0.029"/>
    </inertial>
  </link>
  <link name="bracket">
    <inertial>
      <origin xyz="0.01 0.02 0.0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0.00001" ixz="0.0" iyy="0.0004" iyz="0.00002" izz="0.0005"/>
    </inertial>
  </link>
  <link name="fore">
    <inertial>
      <origin xyz="0.15 -0.01 0.02" rpy="-0.3 0.0 0.2"/>
      <mass value="1.3"/>
      <inertia ixx="0.002" ixy="-0.0001" ixz="0.0002" iyy="0.012" iyz="0.0001" izz="0.011"/>
    </inertial>
  </link>
  <link name="telescope">
    <inertial>
      <origin xyz="0.0 0.05 0.01" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.003" ixy="0.0" ixz="0.0001" iyy="0.0009" iyz="0.0" izz="0.0028"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0.04 0.0 0.01" rpy="0.1 0.2 0.3"/>
      <mass value="0.5"/>
      <inertia ixx="0.0006" ixy="0.00002" ixz="0.00001" iyy="0.0005" iyz="0.00003" izz="0.0004"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.02 0.01 0.03" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0002" ixy="0.0" ixz="0.00001" iyy="0.0003" iyz="0.0" izz="0.00025"/>
    </inertial>
  </link>
  <link name="tool"/>

  <joint name="lift" type="prismatic">
    <parent link="base"/><child link="slider"/>
    <origin xyz="0.1 -0.05 0.2" rpy="0.1 0.2 0.3"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="200" velocity="0.5"/>
    <dynamics damping="3.0" friction="1.0"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="slider"/><child link="upper"/>
    <origin xyz="0.05 0.3 -0.02" rpy="-0.4 0.0 0.25"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="2"/>
  </joint>
  <joint name="bracket_mount" type="fixed">
    <parent link="upper"/><child link="bracket"/>
    <origin xyz="0.3 0.02 0.01" rpy="0.0 0.5 -0.2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="bracket"/><child link="fore"/>
    <origin xyz="0.02 0.03 0.1" rpy="0.3 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="2"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="fore"/><child link="telescope"/>
    <origin xyz="0.25 0.01 0.04" rpy="0 0 0.6"/>
    <axis xyz="0 0.8 0.6"/>
    <limit lower="0" upper="0.2" effort="40" velocity="0.3"/>
  </joint>
  <joint name="roll" type="continuous">
    <parent link="telescope"/><child link="wrist"/>
    <origin xyz="0.01 0.12 -0.03" rpy="0.2 -0.3 0.1"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="wrist"/><child link="hand"/>
    <origin xyz="0.06 -0.02 0.03" rpy="0 0 0"/>
    <axis xyz="0 0.6 -0.8"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="3"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="hand"/><child link="tool"/>
    <origin xyz="0.05 0.01 0.08" rpy="0.0 0.0 0.3"/>
  </joint>
</robot>
