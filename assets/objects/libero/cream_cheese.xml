<!-- cream cheese box 0.081 x 0.043 x 0.018, long side along x -->
<mujoco>
  <worldbody>
    <body name="cream_cheese" pos="0 4 2">
      <freejoint name="cream_cheese_joint"/>
      <geom class="object" type="box" size="0.0405 0.0215 0.009" rgba="0.55 0.75 0.95 1"/>
    </body>
  </worldbody>
</mujoco>
