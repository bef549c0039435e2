<!-- The LIBERO kitchen: a 1.0 x 1.2 x 0.05 m table with its top at 0.90 m; the robot stands on
     a pedestal with its base at (-0.66, 0, 0.912). The workspace origin is the table centre. -->
<mujoco>
  <option timestep="0.002" integrator="implicit" cone="pyramidal" iterations="50" tolerance="1e-8"/>
  <size nconmax="300" njmax="1000"/>
  <visual>
    <global offwidth="512" offheight="512"/>
    <quality shadowsize="1024"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <custom>
    <numeric name="robot_base" data="-0.66 0 0.912 0"/>
    <numeric name="table_top" data="0.90"/>
  </custom>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.75 0.75 0.72" rgb2="0.6 0.6 0.58" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="8 8"/>
    <material name="counter" rgba="0.7 0.68 0.64 1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <light pos="1 -1 2.5" dir="-0.5 0.5 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor_mat" contype="1" conaffinity="1"/>
    <body name="table" pos="0 0 0.875">
      <geom name="table_top" type="box" size="0.5 0.6 0.025" material="counter" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
      <geom type="box" size="0.48 0.58 0.42" pos="0 0 -0.445" rgba="0.45 0.38 0.3 1" contype="0" conaffinity="0"/>
    </body>
    <geom name="robot_pedestal" type="box" size="0.12 0.12 0.456" pos="-0.66 0 0.456" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
    <!-- agentview: in front of the table looking back at the robot (+y image-right) -->
    <camera name="agentview" pos="1.1 0 1.75" xyaxes="0 1 0 -0.611 0 0.791" fovy="45"/>
  </worldbody>
</mujoco>
