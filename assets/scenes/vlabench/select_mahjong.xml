<!-- VLABench select_mahjong: six mahjong tiles lying face up in a row, 0.07 m apart, and a
     placemat; the task draws the tile to put on the mat. Tiles: 0.028 x 0.04 x 0.02 boxes,
     origin at the centre. -->
<mujoco model="vlabench_select_mahjong">
  <include file="common.xml"/>
  <default>
    <default class="tile">
      <geom type="box" size="0.014 0.02 0.01" contype="1" conaffinity="1" density="800" friction="1 0.3 0.1" rgba="0.95 0.95 0.88 1"/>
    </default>
    <default class="face">
      <geom type="box" contype="0" conaffinity="0" density="0" group="1"/>
    </default>
  </default>
  <worldbody>
    <!-- placemat: origin at its underside's centre, 0.2 x 0.2 -->
    <body name="placemat" pos="0 0.25 0.78">
      <freejoint name="placemat_joint"/>
      <geom class="object" type="box" size="0.1 0.1 0.002" pos="0 0 0.002" rgba="0.2 0.45 0.6 1" density="500"/>
      <site name="placemat_region" type="box" pos="0 0 0.024" size="0.07 0.07 0.02" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="three_bamboo" pos="-0.2 0 0.8">
      <freejoint name="three_bamboo_joint"/>
      <geom class="tile"/>
      <geom class="face" size="0.004 0.012 0.001" pos="0 0 0.0101" rgba="0.1 0.6 0.2 1"/>
    </body>
    <body name="seven_character" pos="-0.12 0 0.8">
      <freejoint name="seven_character_joint"/>
      <geom class="tile"/>
      <geom class="face" size="0.008 0.008 0.001" pos="0 0 0.0101" rgba="0.8 0.1 0.1 1"/>
    </body>
    <body name="five_dot" pos="-0.05 0 0.8">
      <freejoint name="five_dot_joint"/>
      <geom class="tile"/>
      <geom class="face" size="0.009 0.009 0.001" pos="0 0 0.0101" rgba="0.1 0.2 0.8 1"/>
    </body>
    <body name="north_wind" pos="0.05 0 0.8">
      <freejoint name="north_wind_joint"/>
      <geom class="tile"/>
      <geom class="face" size="0.01 0.004 0.001" pos="0 0 0.0101" rgba="0.1 0.1 0.1 1"/>
    </body>
    <body name="one_bamboo" pos="0.12 0 0.8">
      <freejoint name="one_bamboo_joint"/>
      <geom class="tile"/>
      <geom class="face" size="0.003 0.01 0.001" pos="0 0 0.0101" rgba="0.1 0.6 0.2 1"/>
    </body>
    <body name="two_dot" pos="0.2 0 0.8">
      <freejoint name="two_dot_joint"/>
      <geom class="tile"/>
      <geom class="face" size="0.005 0.012 0.001" pos="0 0 0.0101" rgba="0.1 0.2 0.8 1"/>
    </body>
  </worldbody>
</mujoco>
