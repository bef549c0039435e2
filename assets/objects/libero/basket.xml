<!-- basket 0.170 x 0.157 x 0.141: origin at the centre of its floor underside; the walls stand on the floor plate so that only the plate touches the table. The sampler (sim/task.cc) places it; the pose here only keeps free bodies apart at load. -->
<mujoco>
  <worldbody>
    <body name="basket" pos="2 4 1">
      <freejoint name="basket_joint"/>
      <geom class="object" type="box" size="0.085 0.0785 0.005" pos="0 0 0.005" material="wicker"/>
      <geom class="object" type="box" size="0.005 0.0785 0.0655" pos="0.08 0 0.0755" material="wicker"/>
      <geom class="object" type="box" size="0.005 0.0785 0.0655" pos="-0.08 0 0.0755" material="wicker"/>
      <geom class="object" type="box" size="0.075 0.005 0.0655" pos="0 0.0735 0.0755" material="wicker"/>
      <geom class="object" type="box" size="0.075 0.005 0.0655" pos="0 -0.0735 0.0755" material="wicker"/>
      <site name="basket_contain" pos="0 0 0.07185" size="0.061 0.061 0.069" type="box" rgba="0 1 0 0.1" group="4"/>
    </body>
  </worldbody>
</mujoco>
