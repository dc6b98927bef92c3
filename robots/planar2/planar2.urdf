<?xml version="1.0"?>
<!--
  planar2: the 2-link benchmark of docs/math.md §5.
  2R arm in the vertical y-z plane of the root frame (gravity (0, 0, -9.81) lies in that plane).
  Both joints rotate about +x, so q_i > 0 raises link i; q = 0 means link 1 is horizontal
  (along +y) and q2 is measured relative to link 1.
  Links: uniform rods along their local +y, l1 = 0.5 m, m1 = 2 kg, l2 = 0.4 m, m2 = 1.5 kg,
  centre of mass mid-link. About the COM: I = m l^2 / 12 about x and z (perpendicular to the
  rod); about the rod's own axis (y) a tiny positive 1e-6 * m so the tensor is positive definite.
  See README.md.
-->
<robot name="planar2">
  <link name="base_link"/>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <!-- m l^2/12 = 2 * 0.5^2 / 12 = 0.041666...; rod axis: 1e-6 * 2 -->
      <inertia ixx="0.041666666666666664" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="0.041666666666666664"/>
    </inertial>
    <collision>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.5 0.04"/>
      </geometry>
    </collision>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.5 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0 0.2 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <!-- m l^2/12 = 1.5 * 0.4^2 / 12 = 0.02; rod axis: 1e-6 * 1.5 -->
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="1.5e-06" iyz="0" izz="0.02"/>
    </inertial>
    <collision>
      <origin xyz="0 0.2 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.4 0.04"/>
      </geometry>
    </collision>
  </link>

  <!-- massless tool frame at the tip of link 2 (exercises fixed-joint merging) -->
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0 0.4 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
