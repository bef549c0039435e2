<!-- ketchup bottle lying down, 0.056 x 0.146 x 0.037 -->
<mujoco>
  <worldbody>
    <body name="ketchup" pos="1 4 2">
      <freejoint name="ketchup_joint"/>
      <geom class="object" type="box" size="0.028 0.073 0.0185" rgba="0.8 0.1 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
