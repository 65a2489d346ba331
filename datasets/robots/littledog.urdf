<?xml version="1.0"?>
<!--
  LittleDog (Boston Dynamics) robot description for freedog.

  Numbers: the geometry, the masses, the body inertia and the joint limits are those of the
  public LittleDog URDF of the Drake project (examples/LittleDog, converted from Boston
  Dynamics' own model), as collected in the project's LittleDog notes; the foot radius agrees with
  the thesis (section 4.2: "r ~ 1 cm"); the camera mount follows section 5.2.1 ("a 14 cm
  boom on a saddle on the back").

  Frames: body B at the body centre, x forward, y left, z up. Legs FL, FR, HL, HR; joints per
  leg hip roll hx (axis x), hip pitch hy (axis y), knee k (axis y). All joint origins carry
  identity rotations, so every leg is a roll-pitch-pitch chain in body-aligned axes.

  Choices made here (not in the sources), documented so that users can change them:
  * Link inertias other than the body's are not listed in the sources. Hips are small boxes,
    legs thin rods (I = m (3 r^2 + L^2) / 12 across, m r^2 / 2 along), centre of mass at the
    middle of the segment. They matter only to a dynamic simulator.
  * Feet are separate links on fixed joints (L_foot_joint) so that the foot-sphere centre has
    a frame of its own. Each foot carries a tiny mass (0.001 kg) so that simulators that
    refuse massless links load the file; tools that merge fixed links add it to the lower leg.
    The kinematic model counts it in the total mass.
  * Only the body box and the foot spheres have collision geometry: the legs are visual
    only, so contacts with the ground happen at the feet, as section 4 assumes.
  * Effort and velocity limits (5 N m, 10 rad/s) are plausible figures for the small geared
    motors; the sources do not give them.
  * imu: fixed at the body origin with identity rotation (massless).
  * camera_boom: 0.05 kg thin rod, 0.14 m long, standing up from a saddle at (-0.06, 0, 0.025)
    on the back of the body. camera: 0.1 kg, at the top of the boom (body coordinates
    (-0.06, 0, 0.165)). The camera link frame is in the OpenCV convention (z optical axis
    forward, x right, y down) pitched 30 degrees down toward the ground ahead, so that the
    view covers the terrain the feet will step on (section 5.3). With rpy = (-2pi/3, 0, -pi/2)
    the rotation body <- camera is
        [ 0  -1/2  sqrt(3)/2 ]
        [-1   0    0         ]
        [ 0  -sqrt(3)/2 -1/2 ],
    i.e. optical axis (cos 30, 0, -sin 30) in the body frame.
  Total mass: 1.800 + 4 (0.0623 + 0.1279 + 0.0464 + 0.001) + 0.05 + 0.1 = 2.9004 kg
  (2.7464 kg robot as in the sources, 0.004 kg of feet, 0.15 kg of camera payload).
-->
<robot name="littledog">

  <material name="body_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="leg_blue"><color rgba="0.2 0.3 0.6 1"/></material>
  <material name="foot_black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="camera_red"><color rgba="0.7 0.1 0.1 1"/></material>

  <!-- Body: mass and inertia from the Drake LittleDog URDF; the box is a plausible size. -->
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.800"/>
      <inertia ixx="0.001625" ixy="0" ixz="0" iyy="0.009178" iyz="0" izz="0.008794"/>
    </inertial>
    <visual>
      <geometry><box size="0.24 0.08 0.05"/></geometry>
      <material name="body_grey"/>
    </visual>
    <collision>
      <geometry><box size="0.24 0.08 0.05"/></geometry>
    </collision>
  </link>

  <!-- IMU: at the body origin, axes aligned with the body. -->
  <link name="imu"/>
  <joint name="imu_joint" type="fixed">
    <parent link="body"/>
    <child link="imu"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ===================== FL (front left) ===================== -->
  <link name="fl_hip">
    <inertial>
      <origin xyz="0 0.01180 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.0e-5" iyz="0" izz="1.0e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01180 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip roll: origin (+-0.101, +-0.03625, 0), axis x; limits +-0.6 rad. -->
  <joint name="fl_hx" type="revolute">
    <parent link="body"/>
    <child link="fl_hip"/>
    <origin xyz="0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="fl_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="6.2e-5" ixy="0" ixz="0" iyy="6.2e-5" iyz="0" izz="4.1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip pitch: origin (0, +0.0236, 0) from the hip-roll joint, axis y; limits
       front [-3.5, 2.4] rad. -->
  <joint name="fl_hy" type="revolute">
    <parent link="fl_hip"/>
    <child link="fl_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="fl_lower_leg">
    <inertial>
      <origin xyz="-0.01325 0 -0.04925" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="4.0e-5" iyz="0" izz="1.0e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.01325 0 -0.04925" rpy="0 0.2629957 0"/>
      <geometry><cylinder radius="0.005" length="0.1020"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Knee: upper leg length 0.0751 m, axis y; limits front [-3.1, 1.0] rad. -->
  <joint name="fl_k" type="revolute">
    <parent link="fl_upper_leg"/>
    <child link="fl_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1.0" effort="5.0" velocity="10.0"/>
  </joint>

  <!-- Foot: sphere of radius 0.0103 m; its centre is the link origin. -->
  <link name="fl_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="4.2e-8" ixy="0" ixz="0" iyy="4.2e-8" iyz="0" izz="4.2e-8"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.0103"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <!-- Knee to foot centre: front legs (-0.0265, 0, -0.0985) m. -->
  <joint name="fl_foot_joint" type="fixed">
    <parent link="fl_lower_leg"/>
    <child link="fl_foot"/>
    <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>

  <!-- ===================== FR (front right) ===================== -->
  <link name="fr_hip">
    <inertial>
      <origin xyz="0 -0.01180 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.0e-5" iyz="0" izz="1.0e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01180 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip roll: origin (+-0.101, +-0.03625, 0), axis x; limits +-0.6 rad. -->
  <joint name="fr_hx" type="revolute">
    <parent link="body"/>
    <child link="fr_hip"/>
    <origin xyz="0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="fr_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="6.2e-5" ixy="0" ixz="0" iyy="6.2e-5" iyz="0" izz="4.1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip pitch: origin (0, -0.0236, 0) from the hip-roll joint, axis y; limits
       front [-3.5, 2.4] rad. -->
  <joint name="fr_hy" type="revolute">
    <parent link="fr_hip"/>
    <child link="fr_upper_leg"/>
    <origin xyz="0 -0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="fr_lower_leg">
    <inertial>
      <origin xyz="-0.01325 0 -0.04925" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="4.0e-5" iyz="0" izz="1.0e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.01325 0 -0.04925" rpy="0 0.2629957 0"/>
      <geometry><cylinder radius="0.005" length="0.1020"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Knee: upper leg length 0.0751 m, axis y; limits front [-3.1, 1.0] rad. -->
  <joint name="fr_k" type="revolute">
    <parent link="fr_upper_leg"/>
    <child link="fr_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1.0" effort="5.0" velocity="10.0"/>
  </joint>

  <!-- Foot: sphere of radius 0.0103 m; its centre is the link origin. -->
  <link name="fr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="4.2e-8" ixy="0" ixz="0" iyy="4.2e-8" iyz="0" izz="4.2e-8"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.0103"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <!-- Knee to foot centre: front legs (-0.0265, 0, -0.0985) m. -->
  <joint name="fr_foot_joint" type="fixed">
    <parent link="fr_lower_leg"/>
    <child link="fr_foot"/>
    <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>

  <!-- ===================== HL (hind left) ===================== -->
  <link name="hl_hip">
    <inertial>
      <origin xyz="0 0.01180 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.0e-5" iyz="0" izz="1.0e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01180 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip roll: origin (+-0.101, +-0.03625, 0), axis x; limits +-0.6 rad. -->
  <joint name="hl_hx" type="revolute">
    <parent link="body"/>
    <child link="hl_hip"/>
    <origin xyz="-0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="hl_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="6.2e-5" ixy="0" ixz="0" iyy="6.2e-5" iyz="0" izz="4.1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip pitch: origin (0, +0.0236, 0) from the hip-roll joint, axis y; limits
       hind [-2.4, 3.5] rad. -->
  <joint name="hl_hy" type="revolute">
    <parent link="hl_hip"/>
    <child link="hl_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="hl_lower_leg">
    <inertial>
      <origin xyz="0.01325 0 -0.04925" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="4.0e-5" iyz="0" izz="1.0e-6"/>
    </inertial>
    <visual>
      <origin xyz="0.01325 0 -0.04925" rpy="0 -0.2629957 0"/>
      <geometry><cylinder radius="0.005" length="0.1020"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Knee: upper leg length 0.0751 m, axis y; limits hind [-1.0, 3.1] rad. -->
  <joint name="hl_k" type="revolute">
    <parent link="hl_upper_leg"/>
    <child link="hl_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="3.1" effort="5.0" velocity="10.0"/>
  </joint>

  <!-- Foot: sphere of radius 0.0103 m; its centre is the link origin. -->
  <link name="hl_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="4.2e-8" ixy="0" ixz="0" iyy="4.2e-8" iyz="0" izz="4.2e-8"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.0103"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <!-- Knee to foot centre: hind legs (+0.0265, 0, -0.0985) m. -->
  <joint name="hl_foot_joint" type="fixed">
    <parent link="hl_lower_leg"/>
    <child link="hl_foot"/>
    <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>

  <!-- ===================== HR (hind right) ===================== -->
  <link name="hr_hip">
    <inertial>
      <origin xyz="0 -0.01035 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.0e-5" iyz="0" izz="1.0e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01035 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0207"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hip roll: origin (+-0.101, +-0.03625, 0), axis x; limits +-0.6 rad. -->
  <joint name="hr_hx" type="revolute">
    <parent link="body"/>
    <child link="hr_hip"/>
    <origin xyz="-0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="hr_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="6.2e-5" ixy="0" ixz="0" iyy="6.2e-5" iyz="0" izz="4.1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Hind-right hip-pitch offset: the Drake file lists -0.0207 m here, not -0.0236 m
       as for the other legs. Kept as given (a per-leg parameter), not symmetrised. -->
  <!-- Hip pitch: origin (0, -0.0207, 0) from the hip-roll joint, axis y; limits
       hind [-2.4, 3.5] rad. -->
  <joint name="hr_hy" type="revolute">
    <parent link="hr_hip"/>
    <child link="hr_upper_leg"/>
    <origin xyz="0 -0.0207 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="5.0" velocity="10.0"/>
  </joint>

  <link name="hr_lower_leg">
    <inertial>
      <origin xyz="0.01325 0 -0.04925" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="4.0e-5" iyz="0" izz="1.0e-6"/>
    </inertial>
    <visual>
      <origin xyz="0.01325 0 -0.04925" rpy="0 -0.2629957 0"/>
      <geometry><cylinder radius="0.005" length="0.1020"/></geometry>
      <material name="leg_blue"/>
    </visual>
  </link>
  <!-- Knee: upper leg length 0.0751 m, axis y; limits hind [-1.0, 3.1] rad. -->
  <joint name="hr_k" type="revolute">
    <parent link="hr_upper_leg"/>
    <child link="hr_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="3.1" effort="5.0" velocity="10.0"/>
  </joint>

  <!-- Foot: sphere of radius 0.0103 m; its centre is the link origin. -->
  <link name="hr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="4.2e-8" ixy="0" ixz="0" iyy="4.2e-8" iyz="0" izz="4.2e-8"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.0103"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <!-- Knee to foot centre: hind legs (+0.0265, 0, -0.0985) m. -->
  <joint name="hr_foot_joint" type="fixed">
    <parent link="hr_lower_leg"/>
    <child link="hr_foot"/>
    <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>

  <!-- ===================== camera (section 5.2.1) ===================== -->
  <link name="camera_boom">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8.2e-5" ixy="0" ixz="0" iyy="8.2e-5" iyz="0" izz="4.0e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.004" length="0.14"/></geometry>
      <material name="body_grey"/>
    </visual>
  </link>
  <!-- Saddle on the back of the body: the boom stands up from (-0.06, 0, 0.025). -->
  <joint name="camera_boom_joint" type="fixed">
    <parent link="body"/>
    <child link="camera_boom"/>
    <origin xyz="-0.06 0 0.025" rpy="0 0 0"/>
  </joint>

  <link name="camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.7e-5" ixy="0" ixz="0" iyy="2.7e-5" iyz="0" izz="2.7e-5"/>
    </inertial>
    <visual>
      <geometry><box size="0.04 0.04 0.04"/></geometry>
      <material name="camera_red"/>
    </visual>
  </link>
  <!-- Top of the 14 cm boom. OpenCV camera frame (z forward, x right, y down) pitched 30 deg
       down: rpy (-2pi/3, 0, -pi/2), see the header comment. -->
  <joint name="camera_joint" type="fixed">
    <parent link="camera_boom"/>
    <child link="camera"/>
    <origin xyz="0 0 0.14" rpy="-2.0943951023931953 0 -1.5707963267948966"/>
  </joint>

</robot>
