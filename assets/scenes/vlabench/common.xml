<!-- Shared by every VLABench scene (shared/reference/vlabench_and_robots.md): the Panda at
     (0, -0.4, 0.78) facing +y, a 1.0 x 0.9 m table with its top at 0.78 m, lights, floor and
     the front camera. Timestep 0.002 s; the env derives the substeps from the 10 Hz control
     rate. Collision geoms are boxes (fast in MuJoCo 2.2.2); cylinders and spheres are visual
     only. Contact groups as in robots/panda.xml: world and objects contype 1 / conaffinity 1. -->
<mujoco model="vlabench_common">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicit" cone="pyramidal" iterations="50" tolerance="1e-8"/>
  <size nconmax="300" njmax="1000"/>
  <visual>
    <global offwidth="512" offheight="512"/>
    <quality shadowsize="1024"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <custom>
    <numeric name="robot_base" data="0 -0.4 0.78 1.5708"/>
    <numeric name="table_top" data="0.78"/>
  </custom>

  <include file="../../robots/panda.xml"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="1" density="300" friction="1 0.3 0.1" group="0"/>
      <default class="object_hidden">
        <geom group="3"/>
      </default>
      <default class="object_visual">
        <geom contype="0" conaffinity="0" density="0" group="1"/>
      </default>
    </default>
    <default class="fixture">
      <geom contype="1" conaffinity="1" group="0" friction="1 0.005 0.0001"/>
      <default class="fixture_visual">
        <geom contype="0" conaffinity="0" density="0" group="1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.55 0.55 0.58" rgb2="0.5 0.5 0.53" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="6 6"/>
    <material name="table_wood" rgba="0.72 0.6 0.46 1"/>
    <material name="white" rgba="0.92 0.92 0.9 1"/>
    <material name="dark_wood" rgba="0.42 0.28 0.16 1"/>
  </asset>

  <worldbody>
    <light pos="0 0.2 2.5" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <light pos="1 1 2" dir="-0.5 -0.5 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor_mat" contype="1" conaffinity="1"/>
    <body name="table" pos="0 0.15 0.76">
      <geom name="table_top" type="box" size="0.5 0.45 0.02" material="table_wood" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
      <geom type="box" size="0.025 0.025 0.37" pos="0.46 0.41 -0.39" material="table_wood" contype="0" conaffinity="0"/>
      <geom type="box" size="0.025 0.025 0.37" pos="-0.46 0.41 -0.39" material="table_wood" contype="0" conaffinity="0"/>
      <geom type="box" size="0.025 0.025 0.37" pos="0.46 -0.41 -0.39" material="table_wood" contype="0" conaffinity="0"/>
      <geom type="box" size="0.025 0.025 0.37" pos="-0.46 -0.41 -0.39" material="table_wood" contype="0" conaffinity="0"/>
    </body>
    <geom name="robot_mount" type="box" size="0.11 0.11 0.39" pos="0 -0.45 0.39" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
    <!-- front view: across the table from the robot, looking back at it -->
    <camera name="agentview" pos="0 1.05 1.5" xyaxes="-1 0 0 0 -0.6 0.8" fovy="50"/>
  </worldbody>
</mujoco>
