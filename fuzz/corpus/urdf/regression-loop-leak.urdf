<robot name="two">
 <link name="base"><collision><geometry><box size="1.1 0.1 0.1"/></geometry></collision></link> <link name="l1"><collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision></link>
 <link name="l2"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
 <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
  <axis xyz="0 0 1"/><limit lÿcer="-1" Upper="1" effort="1" velocity="1"/></joint>
 <joint name="j4" type="prismatic"><parent link="l2"/><child link="l2"/><origin xyz="0 0 0.2"/>
  <axis xyz="0 1 0"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
</robot>
