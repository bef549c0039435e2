<!-- plate: diameter 0.138, height 0.019; origin at the centre of its underside -->
<mujoco>
  <worldbody>
    <body name="plate" pos="4 4 2">
      <freejoint name="plate_joint"/>
      <geom class="object" type="box" size="0.065 0.065 0.004" pos="0 0 0.004" rgba="0.92 0.92 0.9 1" group="3"/>
      <geom class="object" type="box" size="0.069 0.004 0.0095" pos="0 0.065 0.0095" group="3"/>
      <geom class="object" type="box" size="0.069 0.004 0.0095" pos="0 -0.065 0.0095" group="3"/>
      <geom class="object" type="box" size="0.004 0.061 0.0095" pos="0.065 0 0.0095" group="3"/>
      <geom class="object" type="box" size="0.004 0.061 0.0095" pos="-0.065 0 0.0095" group="3"/>
      <site name="plate_top" type="box" pos="0 0 0.009" size="0.055 0.055 0.005" rgba="0 1 0 0.1" group="4"/>
      <geom class="object_visual" type="cylinder" size="0.069 0.0095" pos="0 0 0.0095" rgba="0.93 0.93 0.9 1"/>
    </body>
  </worldbody>
</mujoco>
