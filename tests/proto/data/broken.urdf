<?xml version="1.0"?>
<!-- A URDF that cannot be imported: the joint's parent link does not exist. -->
<robot name="broken">
  <link name="base"/>
  <link name="lid"/>
  <joint name="hinge" type="revolute">
    <parent link="bsae"/>
    <child link="lid"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
