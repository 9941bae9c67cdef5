<?xml version="1.0"?>
<!-- The simulated peel arm (config/arm.yaml; kinematics in peel_ros/core/kinematics.py).
     Base at the origin, z up. joint1, joint2: revolute about z, links 0.30 m, at height 0.30 m on a base
     column. joint3: revolute about z at the wrist point (passive on the real robot: q3 = -(q1+q2) keeps the
     bar parallel to world +x). joint4: revolute about the bar axis (x) = Theta. The plate (100 x 100 x 5 mm)
     is fixed 0.50 m from the wrist; the frame of link "plate" (and its alias "plate_top") is the centre of
     the plate's TOP surface, on the bar axis; the plate body lies below it (box centre at z = -2.5 mm).
     Joint limits equal config/arm.yaml (acceleration limits are not a URDF field: see arm.yaml).
     Joint "velocity" limits in rad/s, effort in N m. All link masses are plausible aluminium parts. -->
<robot name="peel_arm">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.3 1"/></material>
  <material name="steel"><color rgba="0.75 0.75 0.8 1"/></material>
  <material name="plate_white"><color rgba="0.92 0.92 0.92 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.0825" ixy="0" ixz="0" iyy="0.0825" iyz="0" izz="0.0125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.28"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.28"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="50.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="2.08e-4" ixy="0" ixz="0" iyy="7.58e-3" iyz="0" izz="7.63e-3"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.04 0.03"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="30.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="1.67e-4" ixy="0" ixz="0" iyy="6.06e-3" iyz="0" izz="6.11e-3"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.04 0.03"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="wrist"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="wrist">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="6.0e-5" ixy="0" ixz="0" iyy="6.0e-5" iyz="0" izz="6.0e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="wrist"/>
    <child link="bar"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="5.0" velocity="35.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <!-- the bar's geometry stops 10 mm short of the plate edge so nothing sticks up through the plate -->
  <link name="bar">
    <inertial>
      <origin xyz="0.22 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="4.85e-3" iyz="0" izz="4.85e-3"/>
    </inertial>
    <visual>
      <origin xyz="0.22 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.44"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0.22 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.44"/></geometry>
    </collision>
  </link>

  <joint name="plate_joint" type="fixed">
    <parent link="bar"/>
    <child link="plate"/>
    <origin xyz="0.50 0 0" rpy="0 0 0"/>
  </joint>

  <link name="plate">
    <inertial>
      <origin xyz="0 0 -0.0025" rpy="0 0 0"/>
      <mass value="0.135"/>
      <inertia ixx="1.128e-4" ixy="0" ixz="0" iyy="1.128e-4" iyz="0" izz="2.25e-4"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0025" rpy="0 0 0"/>
      <geometry><box size="0.10 0.10 0.005"/></geometry>
      <material name="plate_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0025" rpy="0 0 0"/>
      <geometry><box size="0.10 0.10 0.005"/></geometry>
    </collision>
  </link>

  <joint name="plate_top_joint" type="fixed">
    <parent link="plate"/>
    <child link="plate_top"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- alias frame: centre of the plate's top surface (= the plate link frame) -->
  <link name="plate_top">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-4"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
</robot>
