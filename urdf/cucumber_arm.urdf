<?xml version="1.0"?>
<robot name="cucumber_arm">
  <mujoco>
    <compiler fusestatic="false"/>
  </mujoco>
  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.02"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.02"/>
      </geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.135" rpy="0 0 -1.5707963267948966"/>
      <mass value="0.4750088092227768"/>
      <inertia ixx="0.002933179396950647" ixy="0" ixz="0" iyy="0.002933179396950647" iyz="0" izz="9.500176184455536e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.135" rpy="0 0 -1.5707963267948966"/>
      <geometry>
        <cylinder radius="0.02" length="0.27"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.135" rpy="0 0 -1.5707963267948966"/>
      <geometry>
        <cylinder radius="0.02" length="0.27"/>
      </geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.1423 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.5006944707585269"/>
      <inertia ixx="0.0034296386270044974" ixy="0" ixz="0" iyy="0.0034296386270044974" iyz="0" izz="0.00010013889415170539"/>
    </inertial>
    <visual>
      <origin xyz="0.1423 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.2846"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.1423 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.2846"/>
      </geometry>
    </collision>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.2165 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.7617733866424531"/>
      <inertia ixx="0.011978188212681486" ixy="0" ixz="0" iyy="0.011978188212681486" iyz="0" izz="0.00015235467732849063"/>
    </inertial>
    <visual>
      <origin xyz="0.2165 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.433"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.2165 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.433"/>
      </geometry>
    </collision>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.0838 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.2948573200953236"/>
      <inertia ixx="0.0007196916783196004" ixy="0" ixz="0" iyy="0.0007196916783196004" iyz="0" izz="5.8971464019064724e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0838 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.1676"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0838 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.1676"/>
      </geometry>
    </collision>
  </link>
  <link name="tool"/>
  <joint name="waist" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="10.0" velocity="0.5"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.27" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.5707963267948966" effort="10.0" velocity="0.5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.2846 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="0" effort="10.0" velocity="0.5"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.433 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="10.0" velocity="0.5"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool"/>
    <origin xyz="0.1676 0 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
</robot>
