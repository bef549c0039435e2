<!-- VLABench select_book: a low bookshelf (open at the top, slots 0.09 m apart) holding three
     upright books; the task draws the book to take. Books: origin at the centre. -->
<mujoco model="vlabench_select_book">
  <include file="common.xml"/>
  <worldbody>
    <!-- bookshelf: origin at the centre of its base's underside, 0.3 x 0.16 -->
    <body name="bookshelf" pos="0 0.3 0.78">
      <freejoint name="bookshelf_joint"/>
      <geom class="object" type="box" size="0.15 0.08 0.005" pos="0 0 0.005" material="dark_wood" density="1000"/>
      <geom class="object" type="box" size="0.15 0.005 0.09" pos="0 0.075 0.1" material="dark_wood"/>
      <geom class="object" type="box" size="0.005 0.08 0.09" pos="0.145 0 0.1" material="dark_wood"/>
      <geom class="object" type="box" size="0.005 0.08 0.09" pos="-0.145 0 0.1" material="dark_wood"/>
      <geom class="object" type="box" size="0.004 0.06 0.02" pos="0.045 0 0.03" material="dark_wood"/>
      <geom class="object" type="box" size="0.004 0.06 0.02" pos="-0.045 0 0.03" material="dark_wood"/>
      <site name="bookshelf_inside" type="box" pos="0 0 0.1" size="0.14 0.075 0.09" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="hamlet" pos="-0.3 0 0.9">
      <freejoint name="hamlet_joint"/>
      <geom class="object" type="box" size="0.015 0.055 0.085" rgba="0.7 0.1 0.1 1"/>
      <geom class="object_visual" type="box" size="0.016 0.03 0.01" pos="0 0 0.05" rgba="0.95 0.85 0.3 1"/>
    </body>
    <body name="moby_dick" pos="-0.3 0.2 0.9">
      <freejoint name="moby_dick_joint"/>
      <geom class="object" type="box" size="0.015 0.055 0.085" rgba="0.1 0.3 0.7 1"/>
      <geom class="object_visual" type="box" size="0.016 0.03 0.01" pos="0 0 0.05" rgba="0.9 0.9 0.9 1"/>
    </body>
    <body name="ulysses" pos="0.3 0 0.9">
      <freejoint name="ulysses_joint"/>
      <geom class="object" type="box" size="0.015 0.055 0.085" rgba="0.15 0.55 0.25 1"/>
      <geom class="object_visual" type="box" size="0.016 0.03 0.01" pos="0 0 0.05" rgba="0.1 0.1 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
