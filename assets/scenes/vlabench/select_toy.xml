<!-- VLABench select_toy: three figurines (dinosaur, robot, duck) and an open gift box; the
     task draws the toy to put into the box. Toys: collision boxes, origin at the centre. -->
<mujoco model="vlabench_select_toy">
  <include file="common.xml"/>
  <worldbody>
    <!-- gift box: origin at the centre of its floor's underside, 0.18 x 0.18 x 0.055 -->
    <body name="giftbox" pos="0 0.25 0.78">
      <freejoint name="giftbox_joint"/>
      <geom class="object" type="box" size="0.09 0.09 0.005" pos="0 0 0.005" rgba="0.85 0.2 0.3 1"/>
      <geom class="object" type="box" size="0.09 0.005 0.025" pos="0 0.085 0.035" rgba="0.85 0.2 0.3 1"/>
      <geom class="object" type="box" size="0.09 0.005 0.025" pos="0 -0.085 0.035" rgba="0.85 0.2 0.3 1"/>
      <geom class="object" type="box" size="0.005 0.08 0.025" pos="0.085 0 0.035" rgba="0.85 0.2 0.3 1"/>
      <geom class="object" type="box" size="0.005 0.08 0.025" pos="-0.085 0 0.035" rgba="0.85 0.2 0.3 1"/>
      <geom class="object_visual" type="box" size="0.092 0.012 0.026" pos="0 0 0.035" rgba="0.95 0.85 0.2 1"/>
      <site name="giftbox_contain" type="box" pos="0 0 0.04" size="0.078 0.078 0.03" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="dinosaur" pos="-0.2 0 0.82">
      <freejoint name="dinosaur_joint"/>
      <geom class="object" type="box" size="0.025 0.025 0.03" rgba="0.3 0.7 0.3 1"/>
      <geom class="object_visual" type="capsule" size="0.008 0.02" pos="0 0.02 0.035" quat="1 0.5 0 0" rgba="0.3 0.7 0.3 1"/>
      <geom class="object_visual" type="sphere" size="0.012" pos="0 0.03 0.05" rgba="0.3 0.7 0.3 1"/>
    </body>
    <body name="robot" pos="0 0 0.82">
      <freejoint name="robot_joint"/>
      <geom class="object" type="box" size="0.022 0.022 0.03" pos="0 0 -0.01" rgba="0.6 0.6 0.7 1"/>
      <geom class="object" type="box" size="0.015 0.015 0.012" pos="0 0 0.032" rgba="0.4 0.5 0.8 1"/>
      <geom class="object_visual" type="sphere" size="0.004" pos="0.006 -0.015 0.035" rgba="1 0 0 1"/>
    </body>
    <body name="duck" pos="0.2 0 0.82">
      <freejoint name="duck_joint"/>
      <geom class="object_hidden" type="box" size="0.026 0.026 0.026"/>
      <geom class="object_visual" type="ellipsoid" size="0.03 0.03 0.022" pos="0 0 -0.004" rgba="1 0.85 0.1 1"/>
      <geom class="object_visual" type="sphere" size="0.014" pos="0 -0.012 0.02" rgba="1 0.85 0.1 1"/>
      <geom class="object_visual" type="box" size="0.006 0.008 0.003" pos="0 -0.028 0.02" rgba="1 0.5 0 1"/>
    </body>
  </worldbody>
</mujoco>
