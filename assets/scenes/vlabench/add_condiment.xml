<!-- VLABench add_condiment: a pan on a stove and three condiment bottles (bbq sauce,
     ketchup, salt) lying on their sides; the task draws the condiment. Bottles: collision
     boxes 0.14 m long with the spout toward local +x; sites mark the bottom and the top. -->
<mujoco model="vlabench_add_condiment">
  <include file="common.xml"/>
  <worldbody>
    <!-- the stove top (visual, flush with the table) -->
    <body name="stove" pos="0 0.27 0.7805">
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <geom class="fixture_visual" type="box" size="0.16 0.14 0.0005" rgba="0.12 0.12 0.13 1"/>
      <geom class="fixture_visual" type="cylinder" size="0.08 0.0008" pos="0 0 0.0002" rgba="0.5 0.15 0.1 1"/>
    </body>
    <!-- pan: origin at the centre of its floor's underside, 0.18 x 0.18, walls 0.035 -->
    <body name="pan" pos="0 0.27 0.78">
      <freejoint name="pan_joint"/>
      <geom class="object" type="box" size="0.09 0.09 0.004" pos="0 0 0.004" rgba="0.25 0.25 0.28 1" density="1500"/>
      <geom class="object" type="box" size="0.09 0.005 0.0175" pos="0 0.085 0.0255" rgba="0.25 0.25 0.28 1"/>
      <geom class="object" type="box" size="0.09 0.005 0.0175" pos="0 -0.085 0.0255" rgba="0.25 0.25 0.28 1"/>
      <geom class="object" type="box" size="0.005 0.08 0.0175" pos="0.085 0 0.0255" rgba="0.25 0.25 0.28 1"/>
      <geom class="object" type="box" size="0.005 0.08 0.0175" pos="-0.085 0 0.0255" rgba="0.25 0.25 0.28 1"/>
      <geom class="object_visual" type="box" size="0.07 0.012 0.006" pos="0.16 0 0.03" rgba="0.1 0.1 0.1 1"/>
      <site name="pan_center" type="box" pos="0 0 0.06" size="0.08 0.08 0.05" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="bbq_sauce" pos="-0.25 0 0.81">
      <freejoint name="bbq_sauce_joint"/>
      <geom class="object" type="box" size="0.055 0.022 0.022" pos="-0.015 0 0" rgba="0.35 0.15 0.08 1"/>
      <geom class="object" type="box" size="0.015 0.01 0.01" pos="0.055 0 0" rgba="0.1 0.1 0.1 1"/>
      <site name="bbq_sauce_bottom" pos="-0.07 0 0" size="0.004" group="4"/>
      <site name="bbq_sauce_top" pos="0.07 0 0" size="0.004" group="4"/>
    </body>
    <body name="ketchup" pos="0 0 0.81">
      <freejoint name="ketchup_joint"/>
      <geom class="object" type="box" size="0.055 0.022 0.022" pos="-0.015 0 0" rgba="0.8 0.08 0.05 1"/>
      <geom class="object" type="box" size="0.015 0.01 0.01" pos="0.055 0 0" rgba="0.95 0.95 0.95 1"/>
      <site name="ketchup_bottom" pos="-0.07 0 0" size="0.004" group="4"/>
      <site name="ketchup_top" pos="0.07 0 0" size="0.004" group="4"/>
    </body>
    <body name="salt" pos="0.25 0 0.81">
      <freejoint name="salt_joint"/>
      <geom class="object" type="box" size="0.055 0.022 0.022" pos="-0.015 0 0" rgba="0.92 0.92 0.95 1"/>
      <geom class="object" type="box" size="0.015 0.01 0.01" pos="0.055 0 0" rgba="0.3 0.5 0.9 1"/>
      <site name="salt_bottom" pos="-0.07 0 0" size="0.004" group="4"/>
      <site name="salt_top" pos="0.07 0 0" size="0.004" group="4"/>
    </body>
  </worldbody>
</mujoco>
