<!-- VLABench select_fruit: four fruits (apple, banana, orange, pear) and a plate; the task
     draws the fruit to put on the plate. Fruit bodies: collision boxes (hidden where a visual
     sphere or capsule shows the shape), origin at the centre. Initial poses are sampled by
     sim/tasks/vlabench/select_fruit.cc. -->
<mujoco model="vlabench_select_fruit">
  <include file="common.xml"/>
  <worldbody>
    <!-- plate: origin at the centre of its underside; 0.18 x 0.18 with a low rim -->
    <body name="plate" pos="0 0.25 0.78">
      <freejoint name="plate_joint"/>
      <geom class="object" type="box" size="0.09 0.09 0.004" pos="0 0 0.004" material="white"/>
      <geom class="object" type="box" size="0.09 0.006 0.008" pos="0 0.084 0.012" material="white"/>
      <geom class="object" type="box" size="0.09 0.006 0.008" pos="0 -0.084 0.012" material="white"/>
      <geom class="object" type="box" size="0.006 0.078 0.008" pos="0.084 0 0.012" material="white"/>
      <geom class="object" type="box" size="0.006 0.078 0.008" pos="-0.084 0 0.012" material="white"/>
      <site name="plate_contain" type="box" pos="0 0 0.033" size="0.06 0.06 0.025" rgba="0 1 0 0.1" group="4"/>
    </body>
    <body name="apple" pos="-0.2 0 0.82">
      <freejoint name="apple_joint"/>
      <geom class="object_hidden" type="box" size="0.028 0.028 0.028"/>
      <geom class="object_visual" type="sphere" size="0.033" rgba="0.8 0.1 0.1 1"/>
      <geom class="object_visual" type="capsule" size="0.003 0.008" pos="0 0 0.035" rgba="0.35 0.2 0.1 1"/>
    </body>
    <body name="banana" pos="-0.1 0 0.82">
      <freejoint name="banana_joint"/>
      <geom class="object_hidden" type="box" size="0.018 0.07 0.016"/>
      <geom class="object_visual" type="capsule" size="0.018 0.055" quat="1 1 0 0" rgba="0.95 0.85 0.2 1"/>
    </body>
    <body name="orange" pos="0.1 0 0.82">
      <freejoint name="orange_joint"/>
      <geom class="object_hidden" type="box" size="0.028 0.028 0.028"/>
      <geom class="object_visual" type="sphere" size="0.034" rgba="1 0.55 0.05 1"/>
    </body>
    <body name="pear" pos="0.2 0 0.82">
      <freejoint name="pear_joint"/>
      <geom class="object_hidden" type="box" size="0.026 0.026 0.035"/>
      <geom class="object_visual" type="ellipsoid" size="0.03 0.03 0.038" rgba="0.7 0.8 0.25 1"/>
    </body>
  </worldbody>
</mujoco>
