<!-- butter 0.076 x 0.040 x 0.017 -->
<mujoco>
  <worldbody>
    <body name="butter" pos="3 4 1">
      <freejoint name="butter_joint"/>
      <geom class="object" type="box" size="0.038 0.02 0.0085" rgba="0.95 0.85 0.35 1"/>
    </body>
  </worldbody>
</mujoco>
