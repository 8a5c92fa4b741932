<?xml version="1.0"?>
<!--
  firetwin: mobile manipulator for fire-extinguisher testing (Chau et al., Part II).

  Tree: chassis (root) -> tracks, camera mast, and the 4-DOF palletizing arm
        chassis -joint_a-> link_1 -joint_b-> link_2 -joint_d-> link_3 -joint_level-> link_4
                -joint_g-> link_5 -joint_nozzle-> nozzle (spray point P)

  Paper coordinates q = [θ1, θ2, θ3, θ4] use absolute link angles (θ2, θ3 from the horizontal).
  This serial tree uses relative angles:
      joint_a = θ1, joint_b = θ2, joint_d = θ3 - θ2, joint_level = -θ3, joint_g = θ4.
  joint_level is passive: the palletizer's parallelogram holds link 4 level.

  Geometry (Table 2): a1 = joint_b.x, d1 = joint_b.z, a2 = joint_d.x, a3 = joint_level.x,
  a4 = joint_g.x, a5 = joint_nozzle.x, y5P = joint_nozzle.z. firetwin reads these numbers
  from here; edit them here.

  Limits: joint_a, joint_b, joint_g are Table 1's. joint_d carries the 30°..165° angle ψ between
  links 2 and 3 (ψ = 180° + joint_d), joint_level carries Table 1's range of θ3 (-120°..15.5°)
  as -θ3. Efforts are actuator limits in paper coordinates: joint_b bounds τ_θ2, joint_d bounds
  τ_θ3 (motor D drives θ3 through the parallelogram), joint_level is the rod's rated torque.
  Velocities: joint_level bounds |dθ3/dt| (motor D), joint_d the relative rate.

  Masses and inertias are design assumptions (see docs/assumptions.md): aluminium box-section
  arms, solid-box / solid-cylinder formulas on the outer dimensions.
  Frame conventions: x forward, y left, z up; arm plane is x-z of link_1; arm joints turn about
  -y so that a positive angle lifts the link. The nozzle sprays along its +x axis; the thermal
  camera looks along its +x axis (y left, z up in the image).
-->
<robot name="fire_manipulator">
  <material name="chassis_red"><color rgba="0.75 0.12 0.10 1"/></material>
  <material name="track_black"><color rgba="0.12 0.12 0.12 1"/></material>
  <material name="arm_yellow"><color rgba="0.95 0.70 0.10 1"/></material>
  <material name="steel"><color rgba="0.60 0.62 0.65 1"/></material>
  <material name="nozzle_blue"><color rgba="0.15 0.35 0.85 1"/></material>
  <material name="extinguisher_red"><color rgba="0.90 0.03 0.05 1"/></material>

  <!-- Tracked chassis. Origin on the ground under the geometric centre. -->
  <link name="chassis">
    <inertial>
      <origin xyz="0 0 0.33" rpy="0 0 0"/>
      <mass value="300"/>
      <inertia ixx="19.1" ixy="0" ixz="0" iyy="67.1" iyz="0" izz="80.0"/>
    </inertial>
    <!-- Visual meshes: assets/, made by assets/generate_meshes.py; the collisions stay boxes. -->
    <visual>
      <origin xyz="0 0 0.325" rpy="0 0 0"/>
      <geometry><mesh filename="../../assets/chassis_body.obj"/></geometry>
      <material name="chassis_red"/>
    </visual>
    <!-- The extinguisher on the rear deck (drawn only: its mass is in the chassis'). -->
    <visual>
      <origin xyz="-0.55 0.22 0.51" rpy="0 0 0"/>
      <geometry><mesh filename="../../assets/extinguisher.obj"/></geometry>
      <material name="extinguisher_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.325" rpy="0 0 0"/>
      <geometry><box size="1.60 0.80 0.35"/></geometry>
    </collision>
  </link>

  <link name="track_left">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="45"/>
      <inertia ixx="0.83" ixy="0" ixz="0" iyy="10.2" iyz="0" izz="9.84"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.60 0.25 0.40"/></geometry>
      <material name="track_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.60 0.25 0.40"/></geometry>
    </collision>
  </link>
  <joint name="track_left_joint" type="fixed">
    <origin xyz="0 0.525 0.20" rpy="0 0 0"/>
    <parent link="chassis"/>
    <child link="track_left"/>
  </joint>

  <link name="track_right">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="45"/>
      <inertia ixx="0.83" ixy="0" ixz="0" iyy="10.2" iyz="0" izz="9.84"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.60 0.25 0.40"/></geometry>
      <material name="track_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.60 0.25 0.40"/></geometry>
    </collision>
  </link>
  <joint name="track_right_joint" type="fixed">
    <origin xyz="0 -0.525 0.20" rpy="0 0 0"/>
    <parent link="chassis"/>
    <child link="track_right"/>
  </joint>

  <!-- Thermal camera on a mast at the rear, looking left (towards the fire) and 30° down. -->
  <link name="thermal_camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.08 0.08"/></geometry>
      <material name="steel"/>
    </visual>
  </link>
  <joint name="camera_mount" type="fixed">
    <origin xyz="-0.65 0 1.60" rpy="0 0.5236 1.5708"/>
    <parent link="chassis"/>
    <child link="thermal_camera"/>
  </joint>

  <!-- Arm. joint_a origin is the paper's frame {0} on the chassis deck. -->
  <link name="link_1">
    <inertial>
      <origin xyz="0.03 0 0.10" rpy="0 0 0"/>
      <mass value="45"/>
      <inertia ixx="0.882" ixy="0" ixz="0" iyy="0.882" iyz="0" izz="1.089"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><mesh filename="../../assets/turret.obj"/></geometry>
      <material name="arm_yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.22" length="0.20"/></geometry>
    </collision>
  </link>
  <joint name="joint_a" type="revolute">
    <origin xyz="0 0 0.50" rpy="0 0 0"/>
    <parent link="chassis"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="900" velocity="1.8"/>
  </joint>

  <link name="link_2">
    <inertial>
      <origin xyz="0.418662198275 0 0" rpy="0 0 0"/>
      <mass value="28"/>
      <inertia ixx="0.1055" ixy="0" ixz="0" iyy="1.695595005134917" iyz="0" izz="1.681595005134917"/>
    </inertial>
    <visual>
      <origin xyz="0.418662198275 0 0" rpy="0 0 0"/>
      <geometry><box size="0.83732439655 0.14 0.16"/></geometry>
      <material name="arm_yellow"/>
    </visual>
    <collision>
      <origin xyz="0.418662198275 0 0" rpy="0 0 0"/>
      <geometry><box size="0.83732439655 0.14 0.16"/></geometry>
    </collision>
  </link>
  <joint name="joint_b" type="revolute">
    <origin xyz="0.100 0 0.185" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.35619449" effort="1400" velocity="1.5"/>
  </joint>

  <link name="link_3">
    <inertial>
      <origin xyz="0.775849670135 0 0" rpy="0 0 0"/>
      <mass value="22"/>
      <inertia ixx="0.0528" ixy="0" ixz="0" iyy="4.44071321142298" iyz="0" izz="4.44071321142298"/>
    </inertial>
    <visual>
      <origin xyz="0.775849670135 0 0" rpy="0 0 0"/>
      <geometry><box size="1.55169934027 0.12 0.12"/></geometry>
      <material name="arm_yellow"/>
    </visual>
    <collision>
      <origin xyz="0.775849670135 0 0" rpy="0 0 0"/>
      <geometry><box size="1.55169934027 0.12 0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint_d" type="revolute">
    <origin xyz="0.83732439655 0 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.61799388" upper="-0.26179939" effort="1400" velocity="3.0"/>
  </joint>

  <link name="link_4">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00813" ixy="0" ixz="0" iyy="0.00987" iyz="0" izz="0.01133"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.12 0.10"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.12 0.10"/></geometry>
    </collision>
  </link>
  <joint name="joint_level" type="revolute">
    <origin xyz="1.55169934027 0 0" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.27052603" upper="2.09439510" effort="1400" velocity="1.5"/>
  </joint>

  <link name="link_5">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0032" ixy="0" ixz="0" iyy="0.0041" iyz="0" izz="0.0041"/>
    </inertial>
    <visual>
      <origin xyz="0.04 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.18"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0.04 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.18"/></geometry>
    </collision>
  </link>
  <joint name="joint_g" type="revolute">
    <origin xyz="0.100 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.57079633" upper="0" effort="120" velocity="3.0"/>
  </joint>

  <!-- Spray point P: a5 along link 5, y5P across it. -->
  <link name="nozzle">
    <inertial>
      <origin xyz="-0.075 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00045" ixy="0" ixz="0" iyy="0.0021" iyz="0" izz="0.0021"/>
    </inertial>
    <visual>
      <origin xyz="-0.075 0 0" rpy="0 1.5707963 0"/>
      <geometry><mesh filename="../../assets/nozzle.obj"/></geometry>
      <material name="nozzle_blue"/>
    </visual>
  </link>
  <joint name="joint_nozzle" type="fixed">
    <origin xyz="0.080 0 0.100" rpy="0 0.7854 0"/>
    <parent link="link_5"/>
    <child link="nozzle"/>
  </joint>
</robot>
