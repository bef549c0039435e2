<!-- Defaults and materials every LIBERO object file uses: density 100 and friction
     (0.95, 0.3, 0.1) as LIBERO's objects have; collision geoms of class "object" are visible
     (group 0) unless a file hides them behind visual geoms (group 3). -->
<mujoco>
  <default>
    <default class="object">
      <geom contype="1" conaffinity="1" density="100" friction="0.95 0.3 0.1" group="0"/>
      <default class="object_visual">
        <geom contype="0" conaffinity="0" density="0" group="1"/>
      </default>
    </default>
    <default class="fixture">
      <geom contype="1" conaffinity="1" friction="1 0.005 0.0001" group="0"/>
      <default class="fixture_visual">
        <geom contype="0" conaffinity="0" density="0" group="1"/>
      </default>
    </default>
  </default>
  <asset>
    <material name="wicker" rgba="0.35 0.22 0.12 1"/>
    <material name="steel" rgba="0.6 0.62 0.65 1" specular="0.6"/>
    <material name="black" rgba="0.08 0.08 0.09 1"/>
    <material name="cabinet_white" rgba="0.9 0.9 0.88 1"/>
    <material name="wood_dark" rgba="0.4 0.26 0.15 1"/>
  </asset>
</mujoco>
