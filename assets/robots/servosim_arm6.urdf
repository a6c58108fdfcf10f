<?xml version="1.0"?>
<!--
  servosim_arm6: a 6-R anthropomorphic arm made for servosim (not a model of
  any product). Joints: shoulder yaw (z), shoulder pitch (y), elbow (y), wrist
  roll (z), pitch (y), roll (z); reach 1.03 m from the shoulder; at q = 0 the
  arm points straight up. Links are solid cylinders along their z; inertias
  are a solid cylinder's about its centre of mass: ixx = iyy = m (3 r^2 + h^2)
  / 12, izz = m r^2 / 2. tool0: the flange, a camera or tool mounts there.
-->
<robot name="servosim_arm6">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.06"/>
      <mass value="4.0"/>
      <inertia ixx="0.0129" ixy="0" ixz="0" iyy="0.0129" iyz="0" izz="0.0162"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06"/>
      <geometry><cylinder radius="0.09" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.06"/>
      <geometry><cylinder radius="0.09" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.12"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" velocity="2.0" effort="200"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.07"/>
      <mass value="3.0"/>
      <inertia ixx="0.008575" ixy="0" ixz="0" iyy="0.008575" iyz="0" izz="0.00735"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.07"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.14"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" velocity="2.0" effort="200"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.225"/>
      <mass value="4.0"/>
      <inertia ixx="0.07" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.225"/>
      <geometry><cylinder radius="0.05" length="0.45"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.225"/>
      <geometry><cylinder radius="0.05" length="0.45"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.45"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.53" upper="2.53" velocity="2.5" effort="100"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="2.5"/>
      <inertia ixx="0.0343333" ixy="0" ixz="0" iyy="0.0343333" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="3.0" effort="30"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="0.8"/>
      <inertia ixx="0.000671667" ixy="0" ixz="0" iyy="0.000671667" iyz="0" izz="0.00049"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.035" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.035" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.08"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" velocity="3.0" effort="30"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.035"/>
      <mass value="0.6"/>
      <inertia ixx="0.00042875" ixy="0" ixz="0" iyy="0.00042875" iyz="0" izz="0.0003675"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.035"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.07"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="4.0" effort="15"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="0.3"/>
      <inertia ixx="9e-05" ixy="0" ixz="0" iyy="9e-05" iyz="0" izz="0.000135"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015"/>
      <geometry><cylinder radius="0.03" length="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.015"/>
      <geometry><cylinder radius="0.03" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="tool0_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.03"/>
  </joint>
  <link name="tool0"/>
</robot>
