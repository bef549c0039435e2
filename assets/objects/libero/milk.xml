<!-- milk carton 0.053 x 0.053 x 0.131 -->
<mujoco>
  <worldbody>
    <body name="milk" pos="2 4 2">
      <freejoint name="milk_joint"/>
      <geom class="object" type="box" size="0.0265 0.0265 0.0655" rgba="0.95 0.95 0.95 1"/>
      <geom class="object_visual" type="box" size="0.0267 0.0267 0.02" pos="0 0 0.03" rgba="0.2 0.4 0.8 1"/>
    </body>
  </worldbody>
</mujoco>
