<!-- Franka Emika Panda built from primitive geoms for fdbench.
     Kinematic chain, joint ranges and masses follow shared/reference/vlabench_and_robots.md;
     joint damping follows LIBERO (0.1 on joints 1-5, 0.01 on 6-7). The arm is driven by torque
     motors (87 N m on joints 1-4, 12 N m on 5-7) so that sim/controller.cc can run
     operational-space control or joint servos with the reference gains. The parallel-jaw
     gripper is one position servo on a tendon averaging both fingers, with an equality
     constraint keeping the fingers symmetric. Collision: capsules and boxes only.
     Contact groups: robot geoms contype 2 / conaffinity 1 (they touch the world and objects,
     never each other); world and objects use contype 1 / conaffinity 1. -->
<mujoco model="panda">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="panda">
      <joint axis="0 0 1" armature="0.1" damping="0.1" solreflimit="0.004 1" solimplimit="0.95 0.99 0.001"/>
      <geom contype="2" conaffinity="1" group="3" rgba="0.9 0.9 0.92 1" friction="1 0.005 0.0001"/>
      <default class="panda_visual">
        <geom contype="0" conaffinity="0" group="1" density="0" rgba="0.95 0.95 0.96 1"/>
      </default>
      <default class="panda_dark">
        <geom contype="0" conaffinity="0" group="1" density="0" rgba="0.15 0.15 0.16 1"/>
      </default>
      <default class="finger">
        <joint axis="0 1 0" type="slide" range="0 0.04" armature="0.01" damping="1"/>
      </default>
      <default class="pad">
        <geom type="box" condim="4" friction="1.2 0.02 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"
              rgba="0.2 0.2 0.2 1" group="3"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="link0" childclass="panda">
      <inertial pos="-0.041 0 0.05" mass="0.63" diaginertia="0.0032 0.0043 0.0044"/>
      <geom class="panda_visual" type="cylinder" size="0.075 0.07" pos="0 0 0.07"/>
      <geom type="capsule" fromto="0 0 0.03 0 0 0.16" size="0.07"/>
      <body name="link1" pos="0 0 0.333">
        <inertial pos="0.0039 0.0021 -0.0476" mass="4.97" diaginertia="0.7034 0.7066 0.0091"/>
        <joint name="joint1" range="-2.8973 2.8973"/>
        <geom type="capsule" fromto="0 0 -0.17 0 0 -0.02" size="0.06"/>
        <geom class="panda_visual" type="capsule" fromto="0 0 -0.18 0 0 -0.01" size="0.062"/>
        <body name="link2" quat="1 -1 0 0">
          <inertial pos="-0.0031 -0.0287 0.0035" mass="0.65" diaginertia="0.008 0.0281 0.026"/>
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom type="capsule" fromto="0 0 -0.05 0 -0.2 0" size="0.06"/>
          <geom class="panda_visual" type="capsule" fromto="0 0 -0.06 0 -0.21 0" size="0.062"/>
          <body name="link3" pos="0 -0.316 0" quat="1 1 0 0">
            <inertial pos="0.0275 0.0393 -0.0665" mass="3.23" diaginertia="0.0372 0.0362 0.0108"/>
            <joint name="joint3" range="-2.8973 2.8973"/>
            <geom type="capsule" fromto="0 0 -0.14 0 0 -0.03" size="0.055"/>
            <geom type="capsule" fromto="0.0825 0 -0.03 0.0825 0 0.03" size="0.055"/>
            <geom class="panda_visual" type="capsule" fromto="0 0 -0.15 0 0 -0.02" size="0.057"/>
            <geom class="panda_dark" type="cylinder" fromto="0.0825 0 -0.06 0.0825 0 0.06" size="0.055"/>
            <body name="link4" pos="0.0825 0 0" quat="1 1 0 0">
              <inertial pos="-0.0532 0.1044 0.0275" mass="3.59" diaginertia="0.0259 0.0196 0.0283"/>
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom type="capsule" fromto="-0.0825 0.1 0 -0.0825 0.3 0" size="0.055"/>
              <geom class="panda_visual" type="capsule" fromto="0 0 0 -0.0825 0.1 0" size="0.057"/>
              <geom class="panda_visual" type="capsule" fromto="-0.0825 0.1 0 -0.0825 0.3 0" size="0.057"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="1 -1 0 0">
                <inertial pos="-0.012 0.041 -0.0384" mass="1.23" diaginertia="0.0355 0.0295 0.0086"/>
                <joint name="joint5" range="-2.8973 2.8973"/>
                <geom type="capsule" fromto="0 0 -0.08 0 0 -0.01" size="0.055"/>
                <geom class="panda_visual" type="capsule" fromto="0 0 -0.09 0 0 0.0" size="0.057"/>
                <body name="link6" quat="1 1 0 0">
                  <inertial pos="0.0601 -0.0141 -0.0105" mass="1.67" diaginertia="0.002 0.0044 0.0054"/>
                  <joint name="joint6" range="-0.0175 3.7525" damping="0.01"/>
                  <geom type="capsule" fromto="0.088 0 -0.02 0.088 0 0.02" size="0.05"/>
                  <geom class="panda_visual" type="capsule" fromto="0 0 0 0.088 0 0" size="0.05"/>
                  <geom class="panda_dark" type="cylinder" fromto="0.088 0 -0.04 0.088 0 0.04" size="0.048"/>
                  <body name="link7" pos="0.088 0 0" quat="1 1 0 0">
                    <inertial pos="0.0105 -0.0043 0.0616" mass="0.74" diaginertia="0.0125 0.01 0.0048"/>
                    <joint name="joint7" range="-2.8973 2.8973" damping="0.01"/>
                    <geom type="capsule" fromto="0 0 0.03 0 0 0.08" size="0.045"/>
                    <geom class="panda_visual" type="cylinder" fromto="0 0 0 0 0 0.107" size="0.045"/>
                    <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834">
                      <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                      <geom type="box" size="0.025 0.1 0.022" pos="0 0 0.035"/>
                      <geom class="panda_visual" type="box" size="0.026 0.102 0.024" pos="0 0 0.035"/>
                      <geom class="panda_dark" type="cylinder" size="0.03 0.006" pos="0 0 0.006"/>
                      <!-- tool-centre point between the finger pads, 0.1034 m along the hand z -->
                      <camera name="eye_in_hand" pos="0.06 0 0.02" quat="0 1 0 0" fovy="75"/>
                      <site name="grip_site" pos="0 0 0.1034" size="0.005" rgba="1 0 0 0.5" group="4"/>
                      <body name="left_finger" pos="0 0 0.0584">
                        <inertial pos="0 0.01 0.025" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7"/>
                        <joint name="finger_left" class="finger"/>
                        <geom class="pad" name="left_pad" size="0.0105 0.005 0.016" pos="0 0.005 0.04"/>
                        <geom type="box" size="0.0105 0.007 0.012" pos="0 0.012 0.012" rgba="0.2 0.2 0.2 1"/>
                        <geom class="panda_dark" type="box" size="0.011 0.008 0.027" pos="0 0.008 0.028"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" quat="0 0 0 1">
                        <inertial pos="0 0.01 0.025" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7"/>
                        <joint name="finger_right" class="finger"/>
                        <geom class="pad" name="right_pad" size="0.0105 0.005 0.016" pos="0 0.005 0.04"/>
                        <geom type="box" size="0.0105 0.007 0.012" pos="0 0.012 0.012" rgba="0.2 0.2 0.2 1"/>
                        <geom class="panda_dark" type="box" size="0.011 0.008 0.027" pos="0 0.008 0.028"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="gripper_split">
      <joint joint="finger_left" coef="0.5"/>
      <joint joint="finger_right" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <joint joint1="finger_left" joint2="finger_right" polycoef="0 1 0 0 0" solref="0.005 1"/>
  </equality>

  <actuator>
    <motor name="tau1" joint="joint1" ctrlrange="-87 87"/>
    <motor name="tau2" joint="joint2" ctrlrange="-87 87"/>
    <motor name="tau3" joint="joint3" ctrlrange="-87 87"/>
    <motor name="tau4" joint="joint4" ctrlrange="-87 87"/>
    <motor name="tau5" joint="joint5" ctrlrange="-12 12"/>
    <motor name="tau6" joint="joint6" ctrlrange="-12 12"/>
    <motor name="tau7" joint="joint7" ctrlrange="-12 12"/>
    <!-- ctrl is the target half-opening in metres: 0.04 open, 0 closed; the grasp force is
         bounded by forcerange -->
    <general name="gripper" tendon="gripper_split" ctrlrange="0 0.04" forcerange="-70 70"
             gainprm="2000" biastype="affine" biasprm="0 -2000 -60"/>
  </actuator>
</mujoco>
