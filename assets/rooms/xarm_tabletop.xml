<!-- The xArm platform's tabletop (sim/bullet/) drawn again for MuJoCo, so that a suite written
     as data (sim/bullet/spec_task.h) runs on either engine in the same coordinates: a 2 x 2 m
     slab with its top at z = 0, the robot's base at the origin on it, the task regions
     relative to a workspace origin 0.40 m in front of the base, and the Bullet twin's
     agentview camera and lights. The Panda stands where the xArm stands. -->
<mujoco>
  <option timestep="0.002" integrator="implicit" cone="pyramidal" iterations="50" tolerance="1e-8"/>
  <size nconmax="300" njmax="1000"/>
  <visual>
    <global offwidth="640" offheight="640"/>
    <quality shadowsize="1024"/>
  </visual>
  <custom>
    <numeric name="robot_base" data="0 0 0 0"/>
    <numeric name="table_top" data="0"/>
    <numeric name="workspace_origin" data="0.40 0"/>
  </custom>
  <worldbody>
    <light pos="0.4 -0.4 1.6" dir="0 0.25 -1" directional="true" diffuse="0.7 0.7 0.7" castshadow="false"/>
    <light pos="1.0 0.5 1.2" dir="-0.6 -0.3 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" rgba="0.35 0.35 0.38 1" contype="0" conaffinity="0"/>
    <body name="table" pos="0 0 -0.05">
      <geom name="table_top" type="box" size="1 1 0.05" rgba="0.55 0.42 0.30 1" contype="1" conaffinity="1"
            friction="1 0.005 0.0001"/>
    </body>
    <camera name="agentview" pos="1.25 0 0.75" xyaxes="0 1 0 -0.6 0 0.8" fovy="45"/>
  </worldbody>
</mujoco>
