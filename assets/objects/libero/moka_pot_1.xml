<!-- moka pot (first of two), as moka_pot.xml -->
<mujoco>
  <worldbody>
    <body name="moka_pot_1" pos="0.5 5 1">
      <freejoint name="moka_pot_1_joint"/>
      <geom class="object" type="box" size="0.035 0.035 0.062" pos="0 0 -0.014" material="steel"/>
      <geom class="object" type="box" size="0.03 0.03 0.014" pos="0 0 0.062" material="steel"/>
      <geom class="object" type="box" size="0.02 0.008 0.03" pos="-0.055 0 0.02" material="black"/>
    </body>
  </worldbody>
</mujoco>
