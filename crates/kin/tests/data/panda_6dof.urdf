<?xml version="1.0"?>
<!-- Test data: fixtures/robots/mobile_panda.urdf with panda_joint7 made fixed, so the arm has
     6 joints. kin refuses it (ModelError::ArmJointCount): the planner supports 7-joint arms only. -->
<!--
  mobile_panda: a holonomic base (x, y, yaw) carrying a Franka Panda arm.

  Joints (q order used by the planner): base_x, base_y (prismatic, m), base_yaw (revolute, rad),
  panda_joint1..7 (revolute, rad). Everything else is fixed; the fingers are fixed fully open.
  Base velocity limits: 0.5 m/s (x), 0.5 m/s (y), 1.0 rad/s (yaw). Base position limits are wide
  (+-10 m, yaw +-10 pi); each problem sets its own workspace limits.

  Mount: panda_link0 at (0.15, 0, 0.2) on base_link, so the shoulder (joint 2) is at z = 0.533.
  The Panda's wrist (joint 6) bends one way only, which leaves a band around shoulder height
  where a horizontal, forward-pointing grasp has no IK solution; with the shoulder at 0.533 m,
  side grasps of objects on 0.6 m surfaces (tcp near z = 0.675) lie well above that band, so
  the hand reaches table tops from above and into the cabinet (floor z = 0.6, 0.4 m high,
  0.2 m deep) horizontally. (A 0.38 m base put the shoulder at 0.713 m, inside the band.)

  Collision geometry: primitives only (box, cylinder, sphere) so parry and PyBullet read the same
  file. Each arm capsule from franka_description's self-collision model (radius + 5 mm margin) is
  written as a cylinder plus two end spheres of the same radius (kin merges them back into one
  capsule). One change: the upper arm near the shoulder belongs to panda_link2 (an extra capsule
  along its -y), and panda_link3's capsule starts 0.11 m from the shoulder (franka's reaches to
  0.03 m, where it overlaps panda_link1's column whenever joint 2 bends past ~60 degrees - an
  artefact of the approximation, not a real collision). Hand and fingers are boxes. Visual
  geometry repeats the collision primitives.

  Home (carry) arm configuration, used whenever the base moves:
    panda_joint1..7 = (0, -0.43, 0, -0.3, 0, 2.34, 0.785) rad
  (arm raised almost upright over the base, hand folded down at the top, tcp at z = 1.62 m).
  Every arm primitive stays inside the 0.6 x 0.6 m footprint, and so does a 0.07 x 0.05 x 0.15 m
  box held in any of the grasps Step 2 generates, clear of the arm and the base; all of this
  still holds with +-0.05 rad of slack on every joint. (A lower, folded home would keep the
  arm shorter but leaves no room for a held object.)
  kin::MOBILE_PANDA_HOME holds the same values.
-->
<robot name="mobile_panda">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="white"><color rgba="0.95 0.95 0.95 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.25 1"/></material>

  <!-- ===== Holonomic base: x, y, yaw from the world ===== -->
  <link name="world"/>
  <joint name="base_x" type="prismatic">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="world"/>
    <child link="base_x_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="0.5"/>
  </joint>
  <link name="base_x_link"/>
  <joint name="base_y" type="prismatic">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="0.5"/>
  </joint>
  <link name="base_y_link"/>
  <!-- yaw limits +-10 pi: effectively continuous (problems set their own base limits) -->
  <joint name="base_yaw" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_y_link"/>
    <child link="base_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-31.4159265359" upper="31.4159265359" effort="1000" velocity="1"/>
  </joint>
  <!-- base body: 0.6 x 0.6 x 0.2 m box standing on the floor -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.6 0.6 0.2"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.6 0.6 0.2"/></geometry>
    </collision>
  </link>
  <!-- arm mounted 0.15 m forward of the base centre on the base top (z = 0.2) -->
  <joint name="panda_mount" type="fixed">
    <origin xyz="0.15 0 0.2" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="panda_link0"/>
  </joint>

  <!-- ===== Franka Panda arm (franka_description kinematics and limits) ===== -->
  <link name="panda_link0">
    <visual>
      <origin xyz="-0.075 0 0.06" rpy="0 1.5707963268 0"/>
      <geometry><cylinder radius="0.065" length="0.03"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="-0.09 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="-0.06 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.075 0 0.06" rpy="0 1.5707963268 0"/>
      <geometry><cylinder radius="0.065" length="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.09 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.06 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link1">
    <visual>
      <origin xyz="0 0 -0.1915" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.283"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.333" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1915" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.283"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.333" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963268 0 0"/>
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link2">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 -0.12 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 -0.17 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 -0.07 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.12 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.17 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.07 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963268 0 0"/>
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link3">
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963268 0 0"/>
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link4">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963268 0 0"/>
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link5">
    <visual>
      <origin xyz="0 0 -0.26" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.31" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0.08 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.14"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0.08 -0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0.08 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.26" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.31" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.08 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.08 -0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.08 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link6">
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint7" type="fixed">
    <origin xyz="0.088 0 0" rpy="1.5707963268 0 0"/>
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link7">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.14"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <!-- flange -->
  <joint name="panda_joint8" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
  </joint>
  <link name="panda_link8"/>
  <joint name="panda_hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981634"/>
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
  </joint>
  <!-- hand body as one box (0.07 x 0.21 x 0.07 m) -->
  <link name="panda_hand">
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.07 0.21 0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.07 0.21 0.07"/></geometry>
    </collision>
  </link>
  <!-- fingers FIXED fully open (0.04 m each, 0.08 m between the pads) so the robot has exactly 10 moving joints -->
  <joint name="panda_finger_joint1" type="fixed">
    <origin xyz="0 0.04 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
  </joint>
  <link name="panda_leftfinger">
    <visual>
      <origin xyz="0 0.01 0.027" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.054"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0.01 0.027" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.054"/></geometry>
    </collision>
  </link>
  <joint name="panda_finger_joint2" type="fixed">
    <origin xyz="0 -0.04 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
  </joint>
  <link name="panda_rightfinger">
    <visual>
      <origin xyz="0 -0.01 0.027" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.054"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 -0.01 0.027" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.054"/></geometry>
    </collision>
  </link>
  <!-- tool centre point between the fingertips, 0.1034 m from the hand along z -->
  <joint name="panda_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_tcp"/>
  </joint>
  <link name="panda_tcp"/>
</robot>
