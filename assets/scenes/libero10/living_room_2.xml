<!-- LIBERO-10 living room 2 (tasks 0 and 1): a 0.70 x 1.6 m table with its top at 0.41 m, a
     basket with walls and seven grocery objects, sizes from shared/reference/libero10.md.
     The workspace origin is the table centre at (0, 0, 0.41); initial positions are sampled by
     the task (sim/tasks/libero10/), so every free body starts at a placeholder pose here.
     Collision geoms are boxes (fast in MuJoCo 2.2.2); cylinders are visual only. -->
<mujoco model="libero10_living_room_2">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicit" cone="pyramidal" iterations="50" tolerance="1e-8"/>
  <size nconmax="300" njmax="1000"/>
  <visual>
    <global offwidth="512" offheight="512"/>
    <quality shadowsize="1024"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <custom>
    <!-- where sim::World puts the robot's link0 (a mount stands under it) -->
    <numeric name="robot_base" data="-0.51 0 0.42 0"/>
    <!-- table-top height of the workspace origin -->
    <numeric name="table_top" data="0.41"/>
  </custom>

  <include file="../../robots/panda.xml"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="1" density="100" friction="0.95 0.3 0.1" group="0"/>
      <default class="object_visual">
        <geom contype="0" conaffinity="0" density="0" group="1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.55 0.5 0.45" rgb2="0.5 0.45 0.4" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="6 6"/>
    <material name="wood" rgba="0.78 0.66 0.5 1"/>
    <material name="wicker" rgba="0.35 0.22 0.12 1"/>
  </asset>

  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <light pos="1 -1 2" dir="-0.5 0.5 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor_mat" contype="1" conaffinity="1"/>
    <body name="table" pos="0 0 0.398">
      <geom name="table_top" type="box" size="0.35 0.8 0.012" material="wood" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
      <geom type="box" size="0.02 0.02 0.193" pos="0.32 0.77 -0.205" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" size="0.02 0.02 0.193" pos="-0.32 0.77 -0.205" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" size="0.02 0.02 0.193" pos="0.32 -0.77 -0.205" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" size="0.02 0.02 0.193" pos="-0.32 -0.77 -0.205" material="wood" contype="0" conaffinity="0"/>
    </body>
    <geom name="robot_mount" type="box" size="0.11 0.11 0.21" pos="-0.51 0 0.21" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
    <!-- agentview: from in front of the table looking back at the robot, +y image-right as in
         LIBERO. LIBERO's own pose sees only the near half of our table, so this one stands
         further back and higher, aimed at the workspace centre. -->
    <camera name="agentview" pos="1.0 0 1.35" xyaxes="0 1 0 -0.651 0 0.759" fovy="45"/>

    <!-- the basket: origin at the centre of its floor's underside, 0.170 x 0.157 x 0.141; the
         walls stand on the floor plate so that only the plate touches the table -->
    <body name="basket" pos="0 0.26 0.42">
      <freejoint name="basket_joint"/>
      <geom class="object" type="box" size="0.085 0.0785 0.005" pos="0 0 0.005" material="wicker"/>
      <geom class="object" type="box" size="0.005 0.0785 0.0655" pos="0.08 0 0.0755" material="wicker"/>
      <geom class="object" type="box" size="0.005 0.0785 0.0655" pos="-0.08 0 0.0755" material="wicker"/>
      <geom class="object" type="box" size="0.075 0.005 0.0655" pos="0 0.0735 0.0755" material="wicker"/>
      <geom class="object" type="box" size="0.075 0.005 0.0655" pos="0 -0.0735 0.0755" material="wicker"/>
      <site name="basket_contain" pos="0 0 0.07185" size="0.061 0.061 0.069" type="box" rgba="0 1 0 0.1" group="4"/>
    </body>

    <!-- cans: 0.062 diameter, 0.076 tall; origin at the centre -->
    <body name="alphabet_soup" pos="-0.1 -0.15 0.45">
      <freejoint name="alphabet_soup_joint"/>
      <geom class="object" type="box" size="0.027 0.027 0.038" group="3"/>
      <geom class="object_visual" type="cylinder" size="0.031 0.038" rgba="0.85 0.2 0.15 1"/>
      <geom class="object_visual" type="cylinder" size="0.0312 0.014" rgba="0.95 0.9 0.8 1"/>
    </body>
    <body name="tomato_sauce" pos="-0.1 0.05 0.45">
      <freejoint name="tomato_sauce_joint"/>
      <geom class="object" type="box" size="0.027 0.027 0.038" group="3"/>
      <geom class="object_visual" type="cylinder" size="0.031 0.038" rgba="0.7 0.05 0.05 1"/>
      <geom class="object_visual" type="cylinder" size="0.0312 0.01" pos="0 0 0.015" rgba="0.2 0.55 0.2 1"/>
    </body>
    <!-- boxes: long side along x so the gripper closes across the short side -->
    <body name="cream_cheese" pos="0.1 -0.2 0.42">
      <freejoint name="cream_cheese_joint"/>
      <geom class="object" type="box" size="0.0405 0.0215 0.009" rgba="0.55 0.75 0.95 1"/>
    </body>
    <body name="butter" pos="0.05 0.05 0.42">
      <freejoint name="butter_joint"/>
      <geom class="object" type="box" size="0.038 0.02 0.0085" rgba="0.95 0.85 0.35 1"/>
    </body>
    <body name="ketchup" pos="-0.25 -0.15 0.43">
      <freejoint name="ketchup_joint"/>
      <geom class="object" type="box" size="0.028 0.073 0.0185" rgba="0.8 0.1 0.1 1"/>
    </body>
    <body name="milk" pos="0.05 -0.1 0.48">
      <freejoint name="milk_joint"/>
      <geom class="object" type="box" size="0.0265 0.0265 0.0655" rgba="0.95 0.95 0.95 1"/>
      <geom class="object_visual" type="box" size="0.0267 0.0267 0.02" pos="0 0 0.03" rgba="0.2 0.4 0.8 1"/>
    </body>
    <body name="orange_juice" pos="0 -0.25 0.48">
      <freejoint name="orange_juice_joint"/>
      <geom class="object" type="box" size="0.0265 0.0265 0.0655" rgba="0.98 0.6 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
