<!-- yellow and white mug, 0.12 x 0.095 x 0.10 -->
<mujoco>
  <worldbody>
    <body name="white_yellow_mug" pos="0 4 4">
      <freejoint name="white_yellow_mug_joint"/>
      <geom class="object" type="box" size="0.042 0.042 0.004" pos="0 0 -0.046" rgba="0.96 0.85 0.3 1"/>
      <geom class="object" type="box" size="0.042 0.005 0.05" pos="0 0.037 0" rgba="0.96 0.85 0.3 1"/>
      <geom class="object" type="box" size="0.042 0.005 0.05" pos="0 -0.037 0" rgba="0.96 0.85 0.3 1"/>
      <geom class="object" type="box" size="0.005 0.032 0.05" pos="0.037 0 0" rgba="0.96 0.85 0.3 1"/>
      <geom class="object" type="box" size="0.005 0.032 0.05" pos="-0.037 0 0" rgba="0.96 0.85 0.3 1"/>
      <geom class="object" type="box" size="0.012 0.006 0.03" pos="-0.054 0 0.005" rgba="0.96 0.85 0.3 1"/>
    </body>
  </worldbody>
</mujoco>
