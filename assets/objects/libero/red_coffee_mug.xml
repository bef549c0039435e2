<!-- red coffee mug, 0.12 x 0.095 x 0.10 -->
<mujoco>
  <worldbody>
    <body name="red_coffee_mug" pos="3 4 3">
      <freejoint name="red_coffee_mug_joint"/>
      <geom class="object" type="box" size="0.042 0.042 0.004" pos="0 0 -0.046" rgba="0.75 0.12 0.1 1"/>
      <geom class="object" type="box" size="0.042 0.005 0.05" pos="0 0.037 0" rgba="0.75 0.12 0.1 1"/>
      <geom class="object" type="box" size="0.042 0.005 0.05" pos="0 -0.037 0" rgba="0.75 0.12 0.1 1"/>
      <geom class="object" type="box" size="0.005 0.032 0.05" pos="0.037 0 0" rgba="0.75 0.12 0.1 1"/>
      <geom class="object" type="box" size="0.005 0.032 0.05" pos="-0.037 0 0" rgba="0.75 0.12 0.1 1"/>
      <geom class="object" type="box" size="0.012 0.006 0.03" pos="-0.054 0 0.005" rgba="0.75 0.12 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
