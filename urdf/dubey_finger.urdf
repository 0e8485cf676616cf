<?xml version="1.0"?>
<!--
  Dubey, Crowder & Chappell, "Optimal object grasp using tactile sensors and fuzzy
  logic", Robotica 17, 1999 (seed 001): the test rig of Fig. 3.

  A DC-motor-driven finger presses the object against a rigid support frame that
  carries the photoelastic sensor (PES); the object is held by friction on both faces.
  Rig frame: x from the finger towards the support (the contact normal), z up, gravity
  -z when the rig stands upright.

  * finger_joint (revolute about -y, so a positive angle swings the fingertip towards
    +x, closing the grip): 0 = the finger hanging straight down, which is where its pad
    meets a 7 mm object (the contact is level with the pivot's vertical, so the weight
    the pad carries puts no torque on the finger). Its link lumps the reflected rotor
    and gearhead inertia with the finger: 1.0e-3 kg m^2 about the axis (our choice: a
    coreless DC motor of about 1e-6 kg m^2 behind a 30:1 gearhead, plus an 8 g finger
    whose centre of mass sits 10 mm below the axis), written as a body that exists: a
    disk in the finger's x-z plane (ixx = izz = 5e-4 kg m^2, so that ixx + izz >= iyy, the
    triangle inequality interact.urdf_checks asks for); only iyy acts on the finger's own
    motion about its axis. <dynamics damping> is the
    gearhead's viscous torque (0.03 N m s/rad) and <dynamics friction> its Coulomb
    torque (0.005 N m, 2 % of the effort limit): both our choices. The effort limit
    0.256 N m gives the paper's maximum fingertip force of 3.33 N (sec 3) on the 7 mm
    object: 0.064 N m of return-spring preload + 0.005 N m of gearhead friction +
    3.33 N x 0.0561 m.
  * fingertip: the surface of the foam pad over the FSR, 0.0561 m from the axis: the
    lever of the paper's own steady (torque, force) pairs (125 mN m, 1 N), (140 mN m,
    1.25 N), (150 mN m, 1.45 N) of Figs. 8-10, whose least-squares line is
    F = (tau - 0.069 N m) / 0.0559 m.
  * sensor: the face of the photoelastic sensor on the rigid support, 7 mm from the
    finger's vertical, level with the fingertip.
  * slip_joint (prismatic along -z): the object's slip, positive downwards (along
    gravity when upright), 0 where it was first held. Its link is the 0.063 kg
    stainless steel bar of Fig. 9 (our shape: 50 x 25 x 6.4 mm, 7850 kg/m^3), face on
    the sensor; the plant replaces the mass and thickness for other objects (the
    0.075 kg brass bar of Fig. 10).
-->
<robot name="dubey_finger">
  <link name="frame">
    <visual>
      <origin xyz="-0.01 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.02"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
    </visual>
  </link>

  <joint name="finger_joint" type="revolute">
    <parent link="frame"/>
    <child link="finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.4" effort="0.256" velocity="20.0"/>
    <dynamics damping="0.03" friction="0.005"/>
  </joint>

  <link name="finger">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="5e-4" ixy="0" ixz="0" iyy="0.0009992" iyz="0" izz="5e-4"/>
    </inertial>
    <visual>
      <origin xyz="-0.003 0 -0.028" rpy="0 0 0"/>
      <geometry><box size="0.006 0.02 0.056"/></geometry>
      <material name="aluminium"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
  </link>

  <joint name="fingertip_joint" type="fixed">
    <parent link="finger"/>
    <child link="fingertip"/>
    <origin xyz="0 0 -0.0561" rpy="0 0 0"/>
  </joint>

  <link name="fingertip"/>

  <joint name="sensor_joint" type="fixed">
    <parent link="frame"/>
    <child link="sensor"/>
    <origin xyz="0.007 0 -0.0561" rpy="0 0 0"/>
  </joint>

  <link name="sensor">
    <visual>
      <origin xyz="0.005 0 0" rpy="0 0 0"/>
      <geometry><box size="0.01 0.03 0.06"/></geometry>
      <material name="photoelastic"><color rgba="0.3 0.6 0.9 0.8"/></material>
    </visual>
  </link>

  <joint name="slip_joint" type="prismatic">
    <parent link="frame"/>
    <child link="object"/>
    <origin xyz="0.0038 0 -0.0561" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.05" upper="1.0" effort="100.0" velocity="20.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="object">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.063"/>
      <inertia ixx="1.64e-5" ixy="0" ixz="0" iyy="1.34e-5" iyz="0" izz="3.5e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.0064 0.025 0.05"/></geometry>
      <material name="steel"><color rgba="0.8 0.8 0.85 1"/></material>
    </visual>
  </link>
</robot>
