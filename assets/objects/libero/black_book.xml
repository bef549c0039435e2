<!-- black book standing upright: 0.029 thick (along x), 0.110 wide, 0.134 tall -->
<mujoco>
  <worldbody>
    <body name="black_book" pos="3 5 1">
      <freejoint name="black_book_joint"/>
      <geom class="object" type="box" size="0.0145 0.055 0.067" rgba="0.1 0.1 0.12 1"/>
    </body>
  </worldbody>
</mujoco>
