<!-- chocolate pudding 0.080 x 0.046 x 0.027 -->
<mujoco>
  <worldbody>
    <body name="chocolate_pudding" pos="4 4 1">
      <freejoint name="chocolate_pudding_joint"/>
      <geom class="object" type="box" size="0.04 0.023 0.0135" rgba="0.45 0.25 0.12 1"/>
    </body>
  </worldbody>
</mujoco>
