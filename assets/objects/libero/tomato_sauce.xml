<!-- tomato sauce can: 0.062 diameter, 0.076 tall -->
<mujoco>
  <worldbody>
    <body name="tomato_sauce" pos="4 4 3">
      <freejoint name="tomato_sauce_joint"/>
      <geom class="object" type="box" size="0.027 0.027 0.038" group="3"/>
      <geom class="object_visual" type="cylinder" size="0.031 0.038" rgba="0.7 0.05 0.05 1"/>
      <geom class="object_visual" type="cylinder" size="0.0312 0.01" pos="0 0 0.015" rgba="0.2 0.55 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
