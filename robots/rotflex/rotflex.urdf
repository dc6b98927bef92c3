<?xml version="1.0"?>
<!--
  rotflex: the single flexible-joint link of the paper's example (eqs. 52-60, Table 1),
  docs/math.md §4. One revolute joint about the horizontal +x axis; at q = 0 the link
  points straight up (+z), so with gravity (0, 0, -9.81) the COM height is h cos q and
  g(q) = dV/dq = -m g h sin q (inverted pendulum, the paper's "- m g h sin(theta_m + alpha)").
  m = 0.1 kg, h = L/2 = 0.15 m (L = 0.3 m), inertia about the pivot Jarm = 0.00352 kg m^2:
  I_c,xx = Jarm - m h^2 = 0.00352 - 0.1 * 0.15^2 = 0.00127 kg m^2 about the COM.
  I_c,yy = 0.00127 (not identifiable from a one-axis model; chosen equal to I_c,xx, rod-like),
  I_c,zz = 1e-6 (rod's own axis, tiny but positive). See README.md.
  Limits are +-2 pi because the paper's reference theta_m,d = 5 sin(0.3 t) reaches 5 rad.
-->
<robot name="rotflex">
  <link name="base"/>

  <joint name="arm_joint" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10" velocity="50"/>
  </joint>

  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00127" ixy="0" ixz="0" iyy="0.00127" iyz="0" izz="1e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.3"/>
      </geometry>
    </collision>
  </link>
</robot>
