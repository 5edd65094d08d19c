<!-- Dexter: two 7-DoF WAM-like arms with 4-DoF BH-8-like hands and a pan/tilt stereo head.
     MuJoCo world frame: x ahead, y to the robot's LEFT, z up (right-handed). The robot frame of
     robot.toml (the paper's) is this one mirrored in y: y_robot = -y_world. See README.md. -->
<mujoco model="dexter">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="3"/>
  <size memory="8M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
  </visual>

  <default>
    <default class="robot">
      <geom contype="2" conaffinity="1" rgba="0.55 0.57 0.6 1" condim="3" solref="0.01 1"/>
      <joint armature="0.1" damping="1"/>
      <default class="link"><geom type="capsule"/></default>
      <default class="palm"><geom rgba="0.3 0.3 0.32 1" condim="4" friction="0.4 0.01 0.001"/></default>
      <default class="finger"><geom type="capsule" size="0.011" rgba="0.3 0.3 0.32 1" condim="4" friction="0.4 0.01 0.001"/></default>
      <default class="j1"><joint actuatorfrcrange="-60 60" range="-0.6 2.2"/></default>
      <default class="j2"><joint actuatorfrcrange="-60 60" range="-0.25 1.6"/></default>
      <default class="j3"><joint actuatorfrcrange="-30 30" range="-0.5 1.8"/></default>
      <default class="j4"><joint actuatorfrcrange="-30 30" range="-0.2 2.6" armature="0.05"/></default>
      <default class="j5"><joint actuatorfrcrange="-10 10" range="-1.8 1.8" armature="0.02" damping="0.3"/></default>
      <default class="j6"><joint actuatorfrcrange="-10 10" range="-1.4 1.4" armature="0.02" damping="0.3"/></default>
      <default class="j7"><joint actuatorfrcrange="-5 5" range="-2.5 2.5" armature="0.01" damping="0.2"/></default>
      <default class="spread"><joint range="-0.5 1.0" armature="0.002" damping="0.05"/></default>
      <default class="flex"><joint range="-1.5 0.7" armature="0.002" damping="0.05"/></default>
      <default class="head"><joint armature="0.02" damping="0.5" actuatorfrcrange="-10 10"/></default>
      <default class="finger_servo"><position kp="3" dampratio="1" forcerange="-1.5 1.5"/></default>
      <site type="sphere" size="0.005" group="3"/>
      <default class="cp"><site type="sphere" size="0.006" rgba="0 1 0 0.5"/></default>
      <default class="pad"><site type="box" size="0.0135 0.0135 0.031" rgba="1 1 0 0.2"/></default>
      <default class="ft"><site type="sphere" size="0.004"/></default>
    </default>
    <default class="world">
      <geom contype="1" conaffinity="3" condim="3"/>
      <default class="table"><geom priority="2" friction="0.2 0.005 0.0001"/></default>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.42 0.42" rgb2="0.38 0.38 0.38" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="wood" rgba="0.55 0.45 0.38 1"/>
  </asset>

  <worldbody>
    <light name="top" pos="0.3 0 3" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <light name="front" pos="2 0 2" dir="-1 0 -0.6" diffuse="0.4 0.4 0.4"/>
    <geom name="floor" class="world" type="plane" size="3 3 0.1" material="floor"/>
    <body name="table" childclass="table" pos="0.65 0 0">
      <geom name="table_top" type="box" size="0.35 0.7 0.02" pos="0 0 0.58" material="wood"/>
      <geom name="table_leg" type="box" size="0.05 0.05 0.27999999999999997" pos="0 0 0.27999999999999997" material="wood"/>
    </body>

    <body name="torso" childclass="robot">
      <geom name="torso" type="box" size="0.1 0.16 0.66" pos="-0.12 0 0.66"/>
      <geom name="chest" type="box" size="0.08 0.2 0.06" pos="-0.06 0 1.3"/>
      <body name="head_pan" gravcomp="1" pos="-0.02 0 1.52">
        <inertial pos="0 0 0" mass="1" diaginertia="0.005 0.005 0.005"/>
        <joint name="head_pan" class="head" axis="0 0 1" range="-1.3 1.3"/>
        <geom name="neck" type="cylinder" size="0.03 0.04" pos="0 0 0.04" mass="0"/>
        <body name="head_tilt" gravcomp="1" pos="0 0 0.08">
          <inertial pos="0.03 0 0" mass="1" diaginertia="0.005 0.005 0.005"/>
          <joint name="head_tilt" class="head" axis="0 1 0" range="-0.3 1.4"/>
          <geom name="head" type="box" size="0.04 0.09 0.035" pos="0.02 0 0" mass="0"/>
          <camera name="head_cam_left" pos="0.065 0.05 0" xyaxes="0 -1 0 0 0 1" fovy="60" resolution="320 240"/>
          <camera name="head_cam_right" pos="0.065 -0.05 0" xyaxes="0 -1 0 0 0 1" fovy="60" resolution="320 240"/>
        </body>
      </body>
    <body name="left_base" pos="0 0.25 1.3">
      <geom class="link" type="cylinder" size="0.07 0.06" zaxis="0 1 0" pos="0 -0.02 0" mass="0"/>
      <body name="left_link1" gravcomp="1">
        <inertial pos="0 0 0" mass="4" diaginertia="0.03 0.03 0.03"/>
        <joint name="left_j1" class="j1" axis="0 -1 0"/>
        <body name="left_link2" gravcomp="1">
          <inertial pos="0 0 -0.05" mass="3" diaginertia="0.02 0.02 0.02"/>
          <joint name="left_j2" class="j2" axis="1 0 0"/>
          <geom class="link" type="sphere" size="0.075" mass="0"/>
          <body name="left_link3" gravcomp="1">
            <joint name="left_j3" class="j3" axis="0 0 1"/>
            <geom class="link" fromto="0 0 -0.06 0 0 -0.51" size="0.05" mass="3"/>
            <body name="left_link4" gravcomp="1" pos="0 0 -0.55">
              <joint name="left_j4" class="j4" axis="0 -1 0"/>
              <geom class="link" type="sphere" size="0.055" mass="1"/>
              <body name="left_link5" gravcomp="1">
                <joint name="left_j5" class="j5" axis="0 0 1"/>
                <geom class="link" fromto="0 0 -0.05 0 0 -0.27" size="0.042" mass="1.2"/>
                <body name="left_link6" gravcomp="1" pos="0 0 -0.3">
                  <joint name="left_j6" class="j6" axis="0 -1 0"/>
                  <geom class="link" type="sphere" size="0.04" mass="0.4"/>
                  <body name="left_link7" gravcomp="1">
                    <joint name="left_j7" class="j7" axis="0 0 1"/>
                    <geom class="link" fromto="0 0 -0.01 0 0 -0.055" size="0.035" mass="0.2"/>
                    <body name="left_palm" gravcomp="1" pos="0 0 -0.06">
                      <geom class="palm" type="cylinder" size="0.05 0.01" pos="0 0 -0.01" mass="0.6"/>
                      <site name="left_cp" class="cp" pos="-0 0 -0.0980324"/>
                      <body name="left_f1_knuckle" gravcomp="1" pos="0.02 0.034641 -0.02">
                        <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                        <joint name="left_f1_spread" class="spread" axis="0 0 1"/>
                        <body name="left_f1_prox" gravcomp="1">
                          <joint name="left_f1_flex" class="flex" axis="-0.866025 0.5 0"/>
                          <geom class="finger" fromto="0 0 0 0 0 -0.06" mass="0.08"/>
                          <body name="left_f1_tip" gravcomp="1" pos="0 0 -0.06" quat="0.968912 -0.214258 0.123702 0">
                            <geom class="finger" fromto="0 0 0 0 0 -0.04" size="0.0095" mass="0.04"/>
                            <site name="left_f1_pad" class="pad" pos="0 0 -0.02"/>
                            <site name="left_f1_ft" class="ft" pos="0 0 0"/>
                          </body>
                        </body>
                      </body>
                      <body name="left_f2_knuckle" gravcomp="1" pos="0.02 -0.034641 -0.02">
                        <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                        <joint name="left_f2_spread" class="spread" axis="0 0 -1"/>
                        <body name="left_f2_prox" gravcomp="1">
                          <joint name="left_f2_flex" class="flex" axis="0.866025 0.5 0"/>
                          <geom class="finger" fromto="0 0 0 0 0 -0.06" mass="0.08"/>
                          <body name="left_f2_tip" gravcomp="1" pos="0 0 -0.06" quat="0.968912 0.214258 0.123702 0">
                            <geom class="finger" fromto="0 0 0 0 0 -0.04" size="0.0095" mass="0.04"/>
                            <site name="left_f2_pad" class="pad" pos="0 0 -0.02"/>
                            <site name="left_f2_ft" class="ft" pos="0 0 0"/>
                          </body>
                        </body>
                      </body>
                      <body name="left_f3_knuckle" gravcomp="1" pos="-0.04 4.89859e-18 -0.02">
                        <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                        <body name="left_f3_prox" gravcomp="1">
                          <joint name="left_f3_flex" class="flex" axis="-1.22465e-16 -1 0"/>
                          <geom class="finger" fromto="0 0 0 0 0 -0.06" mass="0.08"/>
                          <body name="left_f3_tip" gravcomp="1" pos="0 0 -0.06" quat="0.968912 -3.02982e-17 -0.247404 0">
                            <geom class="finger" fromto="0 0 0 0 0 -0.04" size="0.0095" mass="0.04"/>
                            <site name="left_f3_pad" class="pad" pos="0 0 -0.02"/>
                            <site name="left_f3_ft" class="ft" pos="0 0 0"/>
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
      </body>
    </body>
    <body name="right_base" pos="0 -0.25 1.3">
      <geom class="link" type="cylinder" size="0.07 0.06" zaxis="0 1 0" pos="0 0.02 0" mass="0"/>
      <body name="right_link1" gravcomp="1">
        <inertial pos="0 0 0" mass="4" diaginertia="0.03 0.03 0.03"/>
        <joint name="right_j1" class="j1" axis="0 -1 0"/>
        <body name="right_link2" gravcomp="1">
          <inertial pos="0 0 -0.05" mass="3" diaginertia="0.02 0.02 0.02"/>
          <joint name="right_j2" class="j2" axis="-1 0 0"/>
          <geom class="link" type="sphere" size="0.075" mass="0"/>
          <body name="right_link3" gravcomp="1">
            <joint name="right_j3" class="j3" axis="0 0 -1"/>
            <geom class="link" fromto="0 0 -0.06 0 0 -0.51" size="0.05" mass="3"/>
            <body name="right_link4" gravcomp="1" pos="0 0 -0.55">
              <joint name="right_j4" class="j4" axis="0 -1 0"/>
              <geom class="link" type="sphere" size="0.055" mass="1"/>
              <body name="right_link5" gravcomp="1">
                <joint name="right_j5" class="j5" axis="0 0 -1"/>
                <geom class="link" fromto="0 0 -0.05 0 0 -0.27" size="0.042" mass="1.2"/>
                <body name="right_link6" gravcomp="1" pos="0 0 -0.3">
                  <joint name="right_j6" class="j6" axis="0 -1 0"/>
                  <geom class="link" type="sphere" size="0.04" mass="0.4"/>
                  <body name="right_link7" gravcomp="1">
                    <joint name="right_j7" class="j7" axis="0 0 -1"/>
                    <geom class="link" fromto="0 0 -0.01 0 0 -0.055" size="0.035" mass="0.2"/>
                    <body name="right_palm" gravcomp="1" pos="0 0 -0.06">
                      <geom class="palm" type="cylinder" size="0.05 0.01" pos="0 0 -0.01" mass="0.6"/>
                      <site name="right_cp" class="cp" pos="-0 0 -0.0980324"/>
                      <body name="right_f1_knuckle" gravcomp="1" pos="0.02 0.034641 -0.02">
                        <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                        <joint name="right_f1_spread" class="spread" axis="0 0 -1"/>
                        <body name="right_f1_prox" gravcomp="1">
                          <joint name="right_f1_flex" class="flex" axis="-0.866025 0.5 0"/>
                          <geom class="finger" fromto="0 0 0 0 0 -0.06" mass="0.08"/>
                          <body name="right_f1_tip" gravcomp="1" pos="0 0 -0.06" quat="0.968912 -0.214258 0.123702 0">
                            <geom class="finger" fromto="0 0 0 0 0 -0.04" size="0.0095" mass="0.04"/>
                            <site name="right_f1_pad" class="pad" pos="0 0 -0.02"/>
                            <site name="right_f1_ft" class="ft" pos="0 0 0"/>
                          </body>
                        </body>
                      </body>
                      <body name="right_f2_knuckle" gravcomp="1" pos="0.02 -0.034641 -0.02">
                        <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                        <joint name="right_f2_spread" class="spread" axis="0 0 1"/>
                        <body name="right_f2_prox" gravcomp="1">
                          <joint name="right_f2_flex" class="flex" axis="0.866025 0.5 0"/>
                          <geom class="finger" fromto="0 0 0 0 0 -0.06" mass="0.08"/>
                          <body name="right_f2_tip" gravcomp="1" pos="0 0 -0.06" quat="0.968912 0.214258 0.123702 0">
                            <geom class="finger" fromto="0 0 0 0 0 -0.04" size="0.0095" mass="0.04"/>
                            <site name="right_f2_pad" class="pad" pos="0 0 -0.02"/>
                            <site name="right_f2_ft" class="ft" pos="0 0 0"/>
                          </body>
                        </body>
                      </body>
                      <body name="right_f3_knuckle" gravcomp="1" pos="-0.04 4.89859e-18 -0.02">
                        <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                        <body name="right_f3_prox" gravcomp="1">
                          <joint name="right_f3_flex" class="flex" axis="-1.22465e-16 -1 0"/>
                          <geom class="finger" fromto="0 0 0 0 0 -0.06" mass="0.08"/>
                          <body name="right_f3_tip" gravcomp="1" pos="0 0 -0.06" quat="0.968912 -3.02982e-17 -0.247404 0">
                            <geom class="finger" fromto="0 0 0 0 0 -0.04" size="0.0095" mass="0.04"/>
                            <site name="right_f3_pad" class="pad" pos="0 0 -0.02"/>
                            <site name="right_f3_ft" class="ft" pos="0 0 0"/>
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
      </body>
    </body>
    </body>

    <!-- the small ball, held by the experimenter on a stick: a mocap holder and a soft weld -->
    <body name="holder" mocap="true" pos="-3 -3 1">
      <geom name="stick" type="capsule" fromto="0.03 0 -0.01 0.35 0 -0.35" size="0.006" contype="0" conaffinity="0" rgba="0.45 0.42 0.38 1"/>
    </body>
    <body name="small_ball" pos="-3 -3 1" childclass="world" gravcomp="1">
      <freejoint name="small_ball"/>
      <geom name="small_ball" type="sphere" size="0.035" mass="0.1" rgba="0.95 0.02 0.02 1" condim="4" friction="0.4 0.01 0.001"/>
      <site name="small_ball" type="sphere" size="0.001"/>
    </body>
    <!-- the large ball: free on the table, in front of a backstop (a rail on its far side) -->
    <body name="stand" mocap="true" pos="-3 4 0.6325">
      <geom name="stand" class="world" type="cylinder" size="0.03 0.0325" rgba="0.5 0.5 0.55 1" priority="2" friction="0.1 0.005 0.0001"/>
    </body>
    <body name="backstop" mocap="true" pos="-3 3.3 0.8">
      <geom name="backstop" class="world" type="box" size="0.02 0.04 0.04" rgba="0.5 0.5 0.55 1" priority="2" friction="0.1 0.005 0.0001"/>
    </body>
    <body name="large_ball" pos="-3 3 0.795" childclass="world">
      <freejoint name="large_ball"/>
      <geom name="large_ball" type="sphere" size="0.13" mass="2.0" rgba="0.95 0.35 0.02 1" condim="4" priority="1" friction="0.7 0.01 0.001"/>
      <site name="large_ball" type="sphere" size="0.001"/>
    </body>
  </worldbody>

  <keyframe>
    <key name="home" qpos="-0.6 0.9 -0.39 0.04 0 1.99 0 0 0 0 -0.3 0 -0.3 -0.07 -0.39 0.04 0 1.99 0 0 0 0 -0.3 0 -0.3 -0.07 -3 -3 1 1 0 0 0 -3 3 0.795 1 0 0 0"
         ctrl="-0.6 0.9 -0.39 0.04 0 1.99 0 0 0 0 0 -0.3 -0.3 -0.07 -0.39 0.04 0 1.99 0 0 0 0 0 -0.3 -0.3 -0.07"
         mpos="-3 -3 1 -3 4 0.6325 -3 3.3 0.8" mquat="1 0 0 0 1 0 0 0 1 0 0 0"/>
  </keyframe>

  <equality>
    <weld name="holder" body1="holder" body2="small_ball" relpose="0 0 0 1 0 0 0" solref="0.01 1"/>
  </equality>

  <actuator>
    <position name="head_pan_a" joint="head_pan" kp="40" dampratio="1" forcerange="-10 10"/>
    <position name="head_tilt_a" joint="head_tilt" kp="40" dampratio="1" forcerange="-10 10"/>
    <position name="left_a1" joint="left_j1" kp="300" dampratio="1" forcerange="-60 60"/>
    <position name="left_a2" joint="left_j2" kp="300" dampratio="1" forcerange="-60 60"/>
    <position name="left_a3" joint="left_j3" kp="150" dampratio="1" forcerange="-30 30"/>
    <position name="left_a4" joint="left_j4" kp="150" dampratio="1" forcerange="-30 30"/>
    <position name="left_a5" joint="left_j5" kp="50" dampratio="1" forcerange="-10 10"/>
    <position name="left_a6" joint="left_j6" kp="50" dampratio="1" forcerange="-10 10"/>
    <position name="left_a7" joint="left_j7" kp="20" dampratio="1" forcerange="-5 5"/>
    <position name="left_spread_a1" class="finger_servo" joint="left_f1_spread"/>
    <position name="left_spread_a2" class="finger_servo" joint="left_f2_spread"/>
    <position name="left_f1_a" class="finger_servo" joint="left_f1_flex"/>
    <position name="left_f2_a" class="finger_servo" joint="left_f2_flex"/>
    <position name="left_f3_a" class="finger_servo" joint="left_f3_flex"/>
    <position name="right_a1" joint="right_j1" kp="300" dampratio="1" forcerange="-60 60"/>
    <position name="right_a2" joint="right_j2" kp="300" dampratio="1" forcerange="-60 60"/>
    <position name="right_a3" joint="right_j3" kp="150" dampratio="1" forcerange="-30 30"/>
    <position name="right_a4" joint="right_j4" kp="150" dampratio="1" forcerange="-30 30"/>
    <position name="right_a5" joint="right_j5" kp="50" dampratio="1" forcerange="-10 10"/>
    <position name="right_a6" joint="right_j6" kp="50" dampratio="1" forcerange="-10 10"/>
    <position name="right_a7" joint="right_j7" kp="20" dampratio="1" forcerange="-5 5"/>
    <position name="right_spread_a1" class="finger_servo" joint="right_f1_spread"/>
    <position name="right_spread_a2" class="finger_servo" joint="right_f2_spread"/>
    <position name="right_f1_a" class="finger_servo" joint="right_f1_flex"/>
    <position name="right_f2_a" class="finger_servo" joint="right_f2_flex"/>
    <position name="right_f3_a" class="finger_servo" joint="right_f3_flex"/>
  </actuator>

  <sensor>
    <touch name="left_f1_touch" site="left_f1_pad"/>
    <force name="left_f1_force" site="left_f1_ft"/>
    <torque name="left_f1_torque" site="left_f1_ft"/>
    <touch name="left_f2_touch" site="left_f2_pad"/>
    <force name="left_f2_force" site="left_f2_ft"/>
    <torque name="left_f2_torque" site="left_f2_ft"/>
    <touch name="left_f3_touch" site="left_f3_pad"/>
    <force name="left_f3_force" site="left_f3_ft"/>
    <torque name="left_f3_torque" site="left_f3_ft"/>
    <touch name="right_f1_touch" site="right_f1_pad"/>
    <force name="right_f1_force" site="right_f1_ft"/>
    <torque name="right_f1_torque" site="right_f1_ft"/>
    <touch name="right_f2_touch" site="right_f2_pad"/>
    <force name="right_f2_force" site="right_f2_ft"/>
    <torque name="right_f2_torque" site="right_f2_ft"/>
    <touch name="right_f3_touch" site="right_f3_pad"/>
    <force name="right_f3_force" site="right_f3_ft"/>
    <torque name="right_f3_torque" site="right_f3_ft"/>
    <camprojection name="small_ball_left" site="small_ball" camera="head_cam_left"/>
    <camprojection name="small_ball_right" site="small_ball" camera="head_cam_right"/>
    <camprojection name="large_ball_left" site="large_ball" camera="head_cam_left"/>
    <camprojection name="large_ball_right" site="large_ball" camera="head_cam_right"/>
  </sensor>
</mujoco>
