<!-- black bowl: diameter 0.107, height 0.05, a hollow box grasped by its rim -->
<mujoco>
  <worldbody>
    <body name="black_bowl" pos="2 5 1">
      <freejoint name="black_bowl_joint"/>
      <geom class="object" type="box" size="0.05 0.05 0.004" pos="0 0 -0.021" material="black"/>
      <geom class="object" type="box" size="0.053 0.004 0.025" pos="0 0.049 0" material="black"/>
      <geom class="object" type="box" size="0.053 0.004 0.025" pos="0 -0.049 0" material="black"/>
      <geom class="object" type="box" size="0.004 0.045 0.025" pos="0.049 0 0" material="black"/>
      <geom class="object" type="box" size="0.004 0.045 0.025" pos="-0.049 0 0" material="black"/>
    </body>
  </worldbody>
</mujoco>
