<!-- VLABench insert_flower: three flowers (rose, tulip, chrysanthemum) standing in a holder,
     and a vase; the task draws the flower to insert. Flowers: a collision box stem 0.22 m long
     (origin at its centre) under a visual blossom. -->
<mujoco model="vlabench_insert_flower">
  <include file="common.xml"/>
  <worldbody>
    <!-- holder: origin at its base's underside; three holes 0.1 apart in a plate 0.06 up -->
    <body name="flower_holder" pos="-0.15 0.05 0.78">
      <freejoint name="flower_holder_joint"/>
      <geom class="object" type="box" size="0.15 0.035 0.005" pos="0 0 0.005" material="dark_wood" density="1500"/>
      <geom class="object" type="box" size="0.005 0.035 0.03" pos="0.145 0 0.04" material="dark_wood"/>
      <geom class="object" type="box" size="0.005 0.035 0.03" pos="-0.145 0 0.04" material="dark_wood"/>
      <geom class="object" type="box" size="0.15 0.01 0.003" pos="0 0.025 0.068" material="dark_wood"/>
      <geom class="object" type="box" size="0.15 0.01 0.003" pos="0 -0.025 0.068" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.015 0.003" pos="0.05 0 0.068" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.015 0.003" pos="-0.05 0 0.068" material="dark_wood"/>
      <geom class="object" type="box" size="0.0175 0.015 0.003" pos="0.1325 0 0.068" material="dark_wood"/>
      <geom class="object" type="box" size="0.0175 0.015 0.003" pos="-0.1325 0 0.068" material="dark_wood"/>
    </body>
    <!-- vase: origin at its floor's underside, 0.09 square, 0.15 tall -->
    <body name="vase" pos="0.15 0.2 0.78">
      <freejoint name="vase_joint"/>
      <geom class="object" type="box" size="0.045 0.045 0.005" pos="0 0 0.005" rgba="0.3 0.45 0.75 1" density="2000"/>
      <geom class="object" type="box" size="0.045 0.006 0.07" pos="0 0.039 0.08" rgba="0.3 0.45 0.75 1"/>
      <geom class="object" type="box" size="0.045 0.006 0.07" pos="0 -0.039 0.08" rgba="0.3 0.45 0.75 1"/>
      <geom class="object" type="box" size="0.006 0.033 0.07" pos="0.039 0 0.08" rgba="0.3 0.45 0.75 1"/>
      <geom class="object" type="box" size="0.006 0.033 0.07" pos="-0.039 0 0.08" rgba="0.3 0.45 0.75 1"/>
      <site name="vase_opening" type="box" pos="0 0 0.08" size="0.033 0.033 0.07" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="rose" pos="-0.3 0 0.95">
      <freejoint name="rose_joint"/>
      <geom class="object" type="box" size="0.006 0.006 0.11" rgba="0.2 0.5 0.2 1"/>
      <geom class="object_visual" type="sphere" size="0.024" pos="0 0 0.13" rgba="0.85 0.05 0.15 1"/>
      <site name="rose_bottom" pos="0 0 -0.11" size="0.004" group="4"/>
    </body>
    <body name="tulip" pos="-0.3 0.1 0.95">
      <freejoint name="tulip_joint"/>
      <geom class="object" type="box" size="0.006 0.006 0.11" rgba="0.2 0.5 0.2 1"/>
      <geom class="object_visual" type="ellipsoid" size="0.018 0.018 0.028" pos="0 0 0.135" rgba="0.95 0.75 0.1 1"/>
      <site name="tulip_bottom" pos="0 0 -0.11" size="0.004" group="4"/>
    </body>
    <body name="chrysanthemum" pos="0.3 0 0.95">
      <freejoint name="chrysanthemum_joint"/>
      <geom class="object" type="box" size="0.006 0.006 0.11" rgba="0.2 0.5 0.2 1"/>
      <geom class="object_visual" type="ellipsoid" size="0.03 0.03 0.014" pos="0 0 0.125" rgba="0.95 0.95 0.85 1"/>
      <site name="chrysanthemum_bottom" pos="0 0 -0.11" size="0.004" group="4"/>
    </body>
  </worldbody>
</mujoco>
