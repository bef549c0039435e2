<!-- VLABench select_painting: three paintings on a board at the back of the table and a push
     button under each. Each button cap slides on a spring (stiffness 300 N/m, preloaded 1.2 N
     against its upper stop, 12 mm travel); sim/tasks/vlabench/select_painting.cc reads the
     press force from the cap's displacement. -->
<mujoco model="vlabench_select_painting">
  <include file="common.xml"/>
  <default>
    <default class="button_cap">
      <joint type="slide" axis="0 0 1" range="-0.012 0" stiffness="300" springref="0.004" damping="2" armature="0.001"/>
      <geom type="box" size="0.022 0.022 0.008" contype="1" conaffinity="1" density="300" group="0"/>
    </default>
  </default>
  <worldbody>
    <body name="easel" pos="0 0.45 0.78">
      <geom class="fixture" type="box" size="0.3 0.01 0.16" pos="0 0 0.22" material="dark_wood"/>
      <geom class="fixture" type="box" size="0.3 0.04 0.03" pos="0 -0.02 0.03" material="dark_wood"/>
    </body>
    <body name="painting_impressionism" pos="-0.18 0.435 1.0">
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <geom class="fixture_visual" type="box" size="0.07 0.004 0.09" rgba="0.55 0.75 0.85 1"/>
      <geom class="fixture_visual" type="sphere" size="0.025" pos="-0.02 -0.003 0.03" rgba="0.95 0.85 0.4 1"/>
      <geom class="fixture_visual" type="box" size="0.07 0.005 0.03" pos="0 0 -0.06" rgba="0.45 0.65 0.35 1"/>
    </body>
    <body name="painting_cubism" pos="0 0.435 1.0">
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <geom class="fixture_visual" type="box" size="0.07 0.004 0.09" rgba="0.6 0.45 0.3 1"/>
      <geom class="fixture_visual" type="box" size="0.03 0.005 0.03" pos="-0.025 0 0.03" quat="0.92 0 0.38 0" rgba="0.85 0.55 0.2 1"/>
      <geom class="fixture_visual" type="box" size="0.025 0.005 0.04" pos="0.03 0 -0.03" rgba="0.3 0.3 0.35 1"/>
    </body>
    <body name="painting_pop_art" pos="0.18 0.435 1.0">
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <geom class="fixture_visual" type="box" size="0.07 0.004 0.09" rgba="1 0.9 0.1 1"/>
      <geom class="fixture_visual" type="sphere" size="0.03" pos="0 -0.003 0.02" rgba="1 0.2 0.6 1"/>
      <geom class="fixture_visual" type="box" size="0.07 0.005 0.015" pos="0 0 -0.065" rgba="0.1 0.6 1 1"/>
    </body>
    <!-- buttons: base on the table, cap top 0.036 above the table at rest -->
    <body name="button_impressionism" pos="-0.18 0.22 0.79">
      <geom class="fixture" type="box" size="0.032 0.032 0.01" rgba="0.25 0.25 0.27 1"/>
      <body name="button_impressionism_cap" pos="0 0 0.018">
        <joint name="button_impressionism_joint" class="button_cap"/>
        <geom class="button_cap" rgba="0.9 0.15 0.15 1"/>
        <site name="button_impressionism_top" pos="0 0 0.008" size="0.005" group="4"/>
      </body>
    </body>
    <body name="button_cubism" pos="0 0.22 0.79">
      <geom class="fixture" type="box" size="0.032 0.032 0.01" rgba="0.25 0.25 0.27 1"/>
      <body name="button_cubism_cap" pos="0 0 0.018">
        <joint name="button_cubism_joint" class="button_cap"/>
        <geom class="button_cap" rgba="0.9 0.15 0.15 1"/>
        <site name="button_cubism_top" pos="0 0 0.008" size="0.005" group="4"/>
      </body>
    </body>
    <body name="button_pop_art" pos="0.18 0.22 0.79">
      <geom class="fixture" type="box" size="0.032 0.032 0.01" rgba="0.25 0.25 0.27 1"/>
      <body name="button_pop_art_cap" pos="0 0 0.018">
        <joint name="button_pop_art_joint" class="button_cap"/>
        <geom class="button_cap" rgba="0.9 0.15 0.15 1"/>
        <site name="button_pop_art_top" pos="0 0 0.008" size="0.005" group="4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
