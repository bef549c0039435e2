<!-- The LIBERO living room: a 0.70 x 1.6 x 0.024 m table with its top at 0.41 m; the robot
     stands on a mount at (-0.51, 0, 0.42). The workspace origin is the table centre. -->
<mujoco>
  <option timestep="0.002" integrator="implicit" cone="pyramidal" iterations="50" tolerance="1e-8"/>
  <size nconmax="300" njmax="1000"/>
  <visual>
    <global offwidth="512" offheight="512"/>
    <quality shadowsize="1024"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <custom>
    <numeric name="robot_base" data="-0.51 0 0.42 0"/>
    <numeric name="table_top" data="0.41"/>
  </custom>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.55 0.5 0.45" rgb2="0.5 0.45 0.4" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="6 6"/>
    <material name="wood" rgba="0.78 0.66 0.5 1"/>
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
  </worldbody>
</mujoco>
