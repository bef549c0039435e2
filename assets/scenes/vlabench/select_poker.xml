<!-- VLABench select_poker: a card stand with three slots 0.12 m apart, one playing card
     standing upright in each; the task draws the card to pick. Cards: 0.06 x 0.09 boxes,
     6 mm thick, origin at the centre. -->
<mujoco model="vlabench_select_poker">
  <include file="common.xml"/>
  <worldbody>
    <!-- card stand: origin at the centre of its base's underside; each slot is an 8 mm gap
         between two blocks -->
    <body name="card_stand" pos="0 0.15 0.78">
      <freejoint name="card_stand_joint"/>
      <site name="card_stand_top" pos="0 0 0.1" size="0.005" group="4"/>
      <geom class="object" type="box" size="0.2 0.035 0.005" pos="0 0 0.005" material="dark_wood" density="1000"/>
      <geom class="object" type="box" size="0.035 0.008 0.012" pos="-0.12 0.012 0.022" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.008 0.012" pos="-0.12 -0.012 0.022" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.008 0.012" pos="0 0.012 0.022" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.008 0.012" pos="0 -0.012 0.022" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.008 0.012" pos="0.12 0.012 0.022" material="dark_wood"/>
      <geom class="object" type="box" size="0.035 0.008 0.012" pos="0.12 -0.012 0.022" material="dark_wood"/>
    </body>
    <body name="ace_of_spades" pos="-0.3 0 0.9">
      <freejoint name="ace_of_spades_joint"/>
      <geom class="object" type="box" size="0.03 0.003 0.045" material="white" density="600"/>
      <geom class="object_visual" type="box" size="0.01 0.0032 0.012" rgba="0.05 0.05 0.05 1"/>
    </body>
    <body name="king_of_hearts" pos="-0.3 0.1 0.9">
      <freejoint name="king_of_hearts_joint"/>
      <geom class="object" type="box" size="0.03 0.003 0.045" material="white" density="600"/>
      <geom class="object_visual" type="box" size="0.016 0.0032 0.025" rgba="0.85 0.1 0.1 1"/>
    </body>
    <body name="seven_of_clubs" pos="0.3 0 0.9">
      <freejoint name="seven_of_clubs_joint"/>
      <geom class="object" type="box" size="0.03 0.003 0.045" material="white" density="600"/>
      <geom class="object_visual" type="box" size="0.006 0.0032 0.03" rgba="0.05 0.05 0.05 1"/>
      <geom class="object_visual" type="box" size="0.02 0.0032 0.006" rgba="0.05 0.05 0.05 1"/>
    </body>
  </worldbody>
</mujoco>
