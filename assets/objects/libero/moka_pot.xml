<!-- moka pot 0.081 x 0.148 x 0.152 (with handle, toward -x): origin at its centre -->
<mujoco>
  <worldbody>
    <body name="moka_pot" pos="0 5 1">
      <freejoint name="moka_pot_joint"/>
      <geom class="object" type="box" size="0.035 0.035 0.062" pos="0 0 -0.014" material="steel"/>
      <geom class="object" type="box" size="0.03 0.03 0.014" pos="0 0 0.062" material="steel"/>
      <geom class="object" type="box" size="0.02 0.008 0.03" pos="-0.055 0 0.02" material="black"/>
    </body>
  </worldbody>
</mujoco>
