<!-- wine bottle: diameter 0.043, height 0.157 -->
<mujoco>
  <worldbody>
    <body name="wine_bottle" pos="2.5 5 1">
      <freejoint name="wine_bottle_joint"/>
      <geom class="object" type="box" size="0.019 0.019 0.0785" group="3"/>
      <geom class="object_visual" type="cylinder" size="0.0215 0.06" pos="0 0 -0.0185" rgba="0.15 0.3 0.12 1"/>
      <geom class="object_visual" type="cylinder" size="0.01 0.02" pos="0 0 0.06" rgba="0.15 0.3 0.12 1"/>
    </body>
  </worldbody>
</mujoco>
