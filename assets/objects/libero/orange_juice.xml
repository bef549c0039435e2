<!-- orange juice carton 0.053 x 0.053 x 0.131 -->
<mujoco>
  <worldbody>
    <body name="orange_juice" pos="3 4 2">
      <freejoint name="orange_juice_joint"/>
      <geom class="object" type="box" size="0.0265 0.0265 0.0655" rgba="0.98 0.6 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
