<!-- The LIBERO study: a 1.0 x 1.2 x 0.05 m desk centred at x = -0.2 with its top at 0.867 m; the
     robot stands at (-0.75, 0, 0.879). The workspace origin is (-0.2, 0, 0.867). -->
<mujoco>
  <option timestep="0.002" integrator="implicit" cone="pyramidal" iterations="50" tolerance="1e-8"/>
  <size nconmax="300" njmax="1000"/>
  <visual>
    <global offwidth="512" offheight="512"/>
    <quality shadowsize="1024"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <custom>
    <numeric name="robot_base" data="-0.75 0 0.879 0"/>
    <numeric name="table_top" data="0.867"/>
    <numeric name="workspace_origin" data="-0.2 0"/>
  </custom>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.45 0.4 0.38" rgb2="0.4 0.36 0.34" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="8 8"/>
    <material name="desk" rgba="0.55 0.4 0.28 1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <light pos="1 -1 2.5" dir="-0.5 0.5 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor_mat" contype="1" conaffinity="1"/>
    <body name="table" pos="-0.2 0 0.842">
      <geom name="table_top" type="box" size="0.5 0.6 0.025" material="desk" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
      <geom type="box" size="0.03 0.03 0.41" pos="0.45 0.55 -0.435" material="desk" contype="0" conaffinity="0"/>
      <geom type="box" size="0.03 0.03 0.41" pos="-0.45 0.55 -0.435" material="desk" contype="0" conaffinity="0"/>
      <geom type="box" size="0.03 0.03 0.41" pos="0.45 -0.55 -0.435" material="desk" contype="0" conaffinity="0"/>
      <geom type="box" size="0.03 0.03 0.41" pos="-0.45 -0.55 -0.435" material="desk" contype="0" conaffinity="0"/>
    </body>
    <geom name="robot_pedestal" type="box" size="0.12 0.12 0.4395" pos="-0.75 0 0.4395" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
    <camera name="agentview" pos="0.9 0 1.72" xyaxes="0 1 0 -0.611 0 0.791" fovy="45"/>
  </worldbody>
</mujoco>
