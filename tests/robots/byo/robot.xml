<!-- byo: a third biped for bipedlab's tests and the robot-file example (docs/robot_files.md).
     Written by hand (not by bipedlab's MJCF builder): its own joint names and axis signs, hip
     axes that do not intersect (1 cm lateral yaw-roll offset, 2 cm vertical roll-pitch offset),
     an ankle roll axis 1.5 cm below the ankle pitch axis, a two-box foot (heel and toe), position
     actuators with force limits, two arms on shoulder joints held by their own actuators.
     Every mass is given explicitly; the answers are listed in robot.toml. -->
<mujoco model="byo">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <default>
    <joint armature="0.01" damping="0.5"/>
    <default class="vis"><geom contype="0" conaffinity="0" rgba="0.6 0.6 0.7 1"/></default>
    <default class="sole"><geom contype="1" conaffinity="1" friction="1 0.005 0.0001" rgba="0.2 0.2 0.2 1"/></default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="10 10 0.05" contype="1" conaffinity="1"/>
    <body name="pelvis" pos="0 0 0.8">
      <freejoint name="root"/>
      <geom name="pelvis_box" class="vis" type="box" size="0.08 0.12 0.05" mass="6.0"/>
      <geom name="torso_box" class="vis" type="box" size="0.07 0.11 0.15" pos="0 0 0.2" mass="4.0"/>
      <site name="imu_site" pos="0 0 0.05" size="0.01"/>
    <body name="l_arm" pos="0 0.16 0.25">
      <joint name="l_shoulder" axis="0 1 0" range="-1.5 1.5"/>
      <geom class="vis" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.025" mass="1.0"/>
    </body>
    <body name="r_arm" pos="0 -0.16 0.25">
      <joint name="r_shoulder" axis="0 1 0" range="-1.5 1.5"/>
      <geom class="vis" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.025" mass="1.0"/>
    </body>
    <body name="l_hip1" pos="0 0.09 -0.05">
      <joint name="l_hip_z" axis="0 0 1" range="-0.6 0.6"/>
      <geom class="vis" type="box" size="0.03 0.03 0.02" pos="0 0 -0.02" mass="0.5"/>
      <body name="l_hip2" pos="0 0.01 -0.04">
        <joint name="l_hip_x" axis="1 0 0" range="-0.5 0.5"/>
        <geom class="vis" type="box" size="0.03 0.03 0.01" pos="0 0 -0.01" mass="0.5"/>
        <body name="l_thigh" pos="0 0 -0.02">
          <joint name="l_hip_y" axis="0 -1 0" range="-0.9 1.8"/>
          <geom class="vis" type="capsule" fromto="0 0 0 0 0 -0.30" size="0.03" mass="2.0"/>
          <body name="l_shin" pos="0 0 -0.30">
            <joint name="l_knee" axis="0 -1 0" pos="0 0.02 0" range="-2.4 0"/>
            <geom class="vis" type="capsule" fromto="0 0 0 0 0 -0.28" size="0.025" mass="1.5"/>
            <body name="l_ankle" pos="0 0 -0.28">
              <joint name="l_ank_y" axis="0 1 0" range="-1.0 0.8"/>
              <geom name="l_ankle_ball" class="vis" type="sphere" size="0.02" mass="0.3"/>
              <body name="l_foot" pos="0 0 -0.015">
                <joint name="l_ank_x" axis="-1 0 0" range="-0.5 0.5"/>
                <geom name="l_heel" class="sole" type="box" pos="-0.01 0 -0.04" size="0.05 0.04 0.01" mass="0.4"/>
                <geom name="l_toe" class="sole" type="box" pos="0.085 0.005 -0.04" size="0.045 0.04 0.01" mass="0.3"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="r_hip1" pos="0 -0.09 -0.05">
      <joint name="r_hip_z" axis="0 0 -1" range="-0.6 0.6"/>
      <geom class="vis" type="box" size="0.03 0.03 0.02" pos="0 0 -0.02" mass="0.5"/>
      <body name="r_hip2" pos="0 -0.01 -0.04">
        <joint name="r_hip_x" axis="-1 0 0" range="-0.5 0.5"/>
        <geom class="vis" type="box" size="0.03 0.03 0.01" pos="0 0 -0.01" mass="0.5"/>
        <body name="r_thigh" pos="0 0 -0.02">
          <joint name="r_hip_y" axis="0 -1 0" range="-0.9 1.8"/>
          <geom class="vis" type="capsule" fromto="0 0 0 0 0 -0.30" size="0.03" mass="2.0"/>
          <body name="r_shin" pos="0 0 -0.30">
            <joint name="r_knee" axis="0 -1 0" pos="0 -0.02 0" range="-2.4 0"/>
            <geom class="vis" type="capsule" fromto="0 0 0 0 0 -0.28" size="0.025" mass="1.5"/>
            <body name="r_ankle" pos="0 0 -0.28">
              <joint name="r_ank_y" axis="0 1 0" range="-1.0 0.8"/>
              <geom name="r_ankle_ball" class="vis" type="sphere" size="0.02" mass="0.3"/>
              <body name="r_foot" pos="0 0 -0.015">
                <joint name="r_ank_x" axis="1 0 0" range="-0.5 0.5"/>
                <geom name="r_heel" class="sole" type="box" pos="-0.01 0 -0.04" size="0.05 0.04 0.01" mass="0.4"/>
                <geom name="r_toe" class="sole" type="box" pos="0.085 -0.005 -0.04" size="0.045 0.04 0.01" mass="0.3"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    </body>
  </worldbody>
  <actuator>
    <position name="l_hip_z_servo" joint="l_hip_z" kp="300" kv="3" forcerange="-60 60"/>
    <position name="l_hip_x_servo" joint="l_hip_x" kp="300" kv="3" forcerange="-60 60"/>
    <position name="l_hip_y_servo" joint="l_hip_y" kp="300" kv="3" forcerange="-60 60"/>
    <position name="l_knee_servo" joint="l_knee" kp="300" kv="3" forcerange="-60 60"/>
    <position name="l_ank_y_servo" joint="l_ank_y" kp="300" kv="3" forcerange="-60 60"/>
    <position name="l_ank_x_servo" joint="l_ank_x" kp="300" kv="3" forcerange="-60 60"/>
    <position name="r_hip_z_servo" joint="r_hip_z" kp="300" kv="3" forcerange="-60 60"/>
    <position name="r_hip_x_servo" joint="r_hip_x" kp="300" kv="3" forcerange="-60 60"/>
    <position name="r_hip_y_servo" joint="r_hip_y" kp="300" kv="3" forcerange="-60 60"/>
    <position name="r_knee_servo" joint="r_knee" kp="300" kv="3" forcerange="-60 60"/>
    <position name="r_ank_y_servo" joint="r_ank_y" kp="300" kv="3" forcerange="-60 60"/>
    <position name="r_ank_x_servo" joint="r_ank_x" kp="300" kv="3" forcerange="-60 60"/>
    <position name="l_shoulder_servo" joint="l_shoulder" kp="50" kv="0.5" forcerange="-10 10"/>
    <position name="r_shoulder_servo" joint="r_shoulder" kp="50" kv="0.5" forcerange="-10 10"/>
  </actuator>
</mujoco>
