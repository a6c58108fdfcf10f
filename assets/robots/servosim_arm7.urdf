<?xml version="1.0"?>
<!--
  servosim_arm7: a 7-R redundant arm made for servosim (not a model of any
  product). Joint axes alternate z, y, z, y, z, y, z (a spherical shoulder, an
  elbow, a spherical wrist); one degree of freedom more than a pose needs (the
  elbow can swing with the tool fixed). Reach 0.92 m from the shoulder; at q =
  0 it points straight up. Links are solid cylinders along their z, inertias a
  solid cylinder's: ixx = iyy = m (3 r^2 + h^2) / 12, izz = m r^2 / 2.
-->
<robot name="servosim_arm7">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.075"/>
      <mass value="5.0"/>
      <inertia ixx="0.0195" ixy="0" ixz="0" iyy="0.0195" iyz="0" izz="0.02025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075"/>
      <geometry><cylinder radius="0.09" length="0.15"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.075"/>
      <geometry><cylinder radius="0.09" length="0.15"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.15"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" velocity="1.7" effort="176"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.095"/>
      <mass value="3.5"/>
      <inertia ixx="0.014226" ixy="0" ixz="0" iyy="0.014226" iyz="0" izz="0.00739375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.065" length="0.19"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.065" length="0.19"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.19"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" velocity="1.7" effort="176"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.105"/>
      <mass value="3.5"/>
      <inertia ixx="0.0165594" ixy="0" ixz="0" iyy="0.0165594" iyz="0" izz="0.00739375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.105"/>
      <geometry><cylinder radius="0.065" length="0.21"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.105"/>
      <geometry><cylinder radius="0.065" length="0.21"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.21"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" velocity="1.75" effort="110"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.095"/>
      <mass value="3.0"/>
      <inertia ixx="0.011725" ixy="0" ixz="0" iyy="0.011725" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.19"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" velocity="2.27" effort="110"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.105"/>
      <mass value="2.7"/>
      <inertia ixx="0.0123525" ixy="0" ixz="0" iyy="0.0123525" iyz="0" izz="0.00486"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.105"/>
      <geometry><cylinder radius="0.06" length="0.21"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.105"/>
      <geometry><cylinder radius="0.06" length="0.21"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.21"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" velocity="2.44" effort="110"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.095"/>
      <mass value="1.7"/>
      <inertia ixx="0.00617667" ixy="0" ixz="0" iyy="0.00617667" iyz="0" izz="0.002125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.05" length="0.19"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.05" length="0.19"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.19"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" velocity="3.14" effort="40"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="1.8"/>
      <inertia ixx="0.002085" ixy="0" ixz="0" iyy="0.002085" iyz="0" izz="0.00225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.08"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="3.14" effort="40"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.3"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.00016" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="tool0_joint" type="fixed">
    <parent link="link7"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.04"/>
  </joint>
  <link name="tool0"/>
</robot>
