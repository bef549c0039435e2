<!-- frying pan: a shallow tray 0.2 x 0.2 x 0.04 with a handle toward -x -->
<mujoco>
  <worldbody>
    <body name="frypan" pos="1.5 5 1">
      <freejoint name="frypan_joint"/>
      <geom class="object" type="box" size="0.1 0.1 0.004" pos="0 0 -0.016" material="black"/>
      <geom class="object" type="box" size="0.1 0.004 0.02" pos="0 0.096 0" material="black"/>
      <geom class="object" type="box" size="0.1 0.004 0.02" pos="0 -0.096 0" material="black"/>
      <geom class="object" type="box" size="0.004 0.092 0.02" pos="0.096 0 0" material="black"/>
      <geom class="object" type="box" size="0.004 0.092 0.02" pos="-0.096 0 0" material="black"/>
      <geom class="object" type="box" size="0.06 0.012 0.006" pos="-0.16 0 0.01" material="black"/>
    </body>
  </worldbody>
</mujoco>
