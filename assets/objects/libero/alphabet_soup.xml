<!-- alphabet soup can: 0.062 diameter, 0.076 tall; origin at the centre -->
<mujoco>
  <worldbody>
    <body name="alphabet_soup" pos="1 4 1">
      <freejoint name="alphabet_soup_joint"/>
      <geom class="object" type="box" size="0.027 0.027 0.038" group="3"/>
      <geom class="object_visual" type="cylinder" size="0.031 0.038" rgba="0.85 0.2 0.15 1"/>
      <geom class="object_visual" type="cylinder" size="0.0312 0.014" rgba="0.95 0.9 0.8 1"/>
    </body>
  </worldbody>
</mujoco>
