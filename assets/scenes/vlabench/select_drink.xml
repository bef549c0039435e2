<!-- VLABench select_drink: a small open fridge (door swung open, open top so the gripper
     reaches in from above) holding three 0.2 m bottles 0.1 m apart (as tall as the walls, so the
     hand clears them while the fingers reach in); the task draws the drink.
     Drinks: hidden collision boxes behind visual cylinders, origin at the centre. -->
<mujoco model="vlabench_select_drink">
  <include file="common.xml"/>
  <worldbody>
    <!-- fridge: origin at the centre of its floor's underside, 0.38 x 0.2, walls 0.2 tall -->
    <body name="fridge" pos="0 0.35 0.78">
      <freejoint name="fridge_joint"/>
      <geom class="object" type="box" size="0.19 0.1 0.01" pos="0 0 0.01" material="white" density="1000"/>
      <geom class="object" type="box" size="0.19 0.01 0.1" pos="0 0.09 0.12" material="white"/>
      <geom class="object" type="box" size="0.01 0.1 0.1" pos="0.18 0 0.12" material="white"/>
      <geom class="object" type="box" size="0.01 0.1 0.1" pos="-0.18 0 0.12" material="white"/>
      <geom class="object" type="box" size="0.17 0.005 0.015" pos="0 -0.095 0.035" material="white"/>
      <!-- the open door, swung out to the right (visual) -->
      <geom class="object_visual" type="box" size="0.005 0.09 0.105" pos="0.2 -0.19 0.12" rgba="0.85 0.87 0.9 1"/>
      <site name="fridge_inside" type="box" pos="0 0 0.12" size="0.17 0.08 0.1" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="cola" pos="-0.3 0 0.85">
      <freejoint name="cola_joint"/>
      <geom class="object_hidden" type="box" size="0.026 0.026 0.1"/>
      <geom class="object_visual" type="cylinder" size="0.03 0.075" pos="0 0 -0.025" rgba="0.75 0.05 0.05 1"/>
      <geom class="object_visual" type="cylinder" size="0.014 0.025" pos="0 0 0.075" rgba="0.3 0.1 0.05 0.9"/>
    </body>
    <body name="sprite" pos="-0.3 0.2 0.85">
      <freejoint name="sprite_joint"/>
      <geom class="object_hidden" type="box" size="0.026 0.026 0.1"/>
      <geom class="object_visual" type="cylinder" size="0.03 0.075" pos="0 0 -0.025" rgba="0.1 0.65 0.3 1"/>
      <geom class="object_visual" type="cylinder" size="0.014 0.025" pos="0 0 0.075" rgba="0.1 0.65 0.3 0.9"/>
    </body>
    <body name="orange_juice" pos="0.3 0 0.85">
      <freejoint name="orange_juice_joint"/>
      <geom class="object" type="box" size="0.026 0.026 0.1" rgba="1 0.6 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
