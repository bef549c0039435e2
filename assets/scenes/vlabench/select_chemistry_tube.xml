<!-- VLABench select_chemistry_tube: four test tubes of coloured solutions standing through
     the holes of a rack; the task draws the solution. Tubes: collision boxes, visual
     cylinders, origin at the centre. -->
<mujoco model="vlabench_select_chemistry_tube">
  <include file="common.xml"/>
  <worldbody>
    <!-- tube stand: origin at the centre of its base's underside; holes 0.04 square, 0.09 apart,
         in a top plate 0.08 above the base -->
    <body name="tube_stand" pos="0 0.15 0.78">
      <freejoint name="tube_stand_joint"/>
      <geom class="object" type="box" size="0.205 0.04 0.005" pos="0 0 0.005" material="white" density="1000"/>
      <geom class="object" type="box" size="0.005 0.04 0.04" pos="0.2 0 0.05" material="white"/>
      <geom class="object" type="box" size="0.005 0.04 0.04" pos="-0.2 0 0.05" material="white"/>
      <geom class="object" type="box" size="0.205 0.01 0.003" pos="0 0.03 0.088" material="white"/>
      <geom class="object" type="box" size="0.205 0.01 0.003" pos="0 -0.03 0.088" material="white"/>
      <geom class="object" type="box" size="0.025 0.02 0.003" pos="0 0 0.088" material="white"/>
      <geom class="object" type="box" size="0.025 0.02 0.003" pos="0.09 0 0.088" material="white"/>
      <geom class="object" type="box" size="0.025 0.02 0.003" pos="-0.09 0 0.088" material="white"/>
      <geom class="object" type="box" size="0.0175 0.02 0.003" pos="0.1825 0 0.088" material="white"/>
      <geom class="object" type="box" size="0.0175 0.02 0.003" pos="-0.1825 0 0.088" material="white"/>
      <site name="tube_stand_inside" type="box" pos="0 0 0.085" size="0.2 0.04 0.085" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="copper_sulfate" pos="-0.3 0 0.9">
      <freejoint name="copper_sulfate_joint"/>
      <geom class="object_hidden" type="box" size="0.012 0.012 0.075"/>
      <geom class="object_visual" type="cylinder" size="0.013 0.075" rgba="0.85 0.9 0.95 0.6"/>
      <geom class="object_visual" type="cylinder" size="0.0125 0.04" pos="0 0 -0.03" rgba="0.1 0.4 0.95 1"/>
    </body>
    <body name="potassium_permanganate" pos="-0.3 0.1 0.9">
      <freejoint name="potassium_permanganate_joint"/>
      <geom class="object_hidden" type="box" size="0.012 0.012 0.075"/>
      <geom class="object_visual" type="cylinder" size="0.013 0.075" rgba="0.85 0.9 0.95 0.6"/>
      <geom class="object_visual" type="cylinder" size="0.0125 0.04" pos="0 0 -0.03" rgba="0.5 0.05 0.55 1"/>
    </body>
    <body name="ferric_chloride" pos="0.3 0 0.9">
      <freejoint name="ferric_chloride_joint"/>
      <geom class="object_hidden" type="box" size="0.012 0.012 0.075"/>
      <geom class="object_visual" type="cylinder" size="0.013 0.075" rgba="0.85 0.9 0.95 0.6"/>
      <geom class="object_visual" type="cylinder" size="0.0125 0.04" pos="0 0 -0.03" rgba="0.8 0.55 0.1 1"/>
    </body>
    <body name="nickel_chloride" pos="0.3 0.1 0.9">
      <freejoint name="nickel_chloride_joint"/>
      <geom class="object_hidden" type="box" size="0.012 0.012 0.075"/>
      <geom class="object_visual" type="cylinder" size="0.013 0.075" rgba="0.85 0.9 0.95 0.6"/>
      <geom class="object_visual" type="cylinder" size="0.0125 0.04" pos="0 0 -0.03" rgba="0.2 0.75 0.3 1"/>
    </body>
  </worldbody>
</mujoco>
