<!--
  KUKA youBot for MuJoCo 2.2.2: holonomic base, 5-DoF arm, two-finger gripper, lidar and a
  panning depth-sensor casing. Meant to be pulled into a world file with
      <include file="physics_options.xml"/>
      <include file="youbot.xml"/>
  The world provides floor, lights and walls. See README.md in this folder for frames, names,
  groups, contact bits and the measured grasp settings.

  Units: SI, angles in RADIANS. The compiler element below is global in MuJoCo (the last one
  read wins), so a world file including this model must also use radians.
  Orientations here use zaxis/quat only.
-->
<mujoco model="youbot">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="youbot">
      <!-- Robot geoms are in group 1 (sensor rays skip it). Visual-only by default. -->
      <geom group="1" contype="0" conaffinity="0" condim="3" rgba="0.6 0.6 0.62 1"/>
      <joint limited="false" damping="0" armature="0"/>
      <site group="1" size="0.01" rgba="1 0 0 1"/>
      <!-- Geoms that touch the world (walls, tables, objects, floor) but never the robot
           itself: contype bit 2 is in no robot conaffinity. conaffinity 5 = bit 1 (world geoms
           with the default contype=1) + bit 4 (world geoms meant to touch the robot only,
           e.g. a table's side when objects stand on a separate top; see README). -->
      <default class="youbot_collision">
        <geom contype="2" conaffinity="5"/>
      </default>
      <!-- Finger pads: high sliding friction plus torsional friction (condim 4); priority=1
           makes pad contacts use these values whatever the object's. solref is in the direct
           form (-stiffness, -damping): the large damping makes MuJoCo's velocity-level
           friction constraint stick hard when the gripper accelerates (turning base), and
           stays stable at the 2 ms step (damping 1000 diverges). Tuned by measurement, see
           README.md. -->
      <default class="youbot_pad">
        <geom contype="2" conaffinity="5" condim="4" friction="1.5 0.02 0.001" priority="1"
              solref="-5000 -500" solimp="0.9 0.95 0.001" rgba="0.15 0.15 0.15 1"/>
      </default>
      <default class="youbot_wheel">
        <joint type="hinge" axis="0 1 0" damping="0.001" armature="0.001"/>
      </default>
      <!-- Arm joints: armature ~ reflected rotor inertia; damping (integrated implicitly by
           MuJoCo's Euler step) caps the unloaded speed near effort/damping, 1.6-2.4 rad/s. -->
      <default class="youbot_arm_joint">
        <joint type="hinge" limited="true"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Base frame = body "base": origin on the floor under the base centre, x forward,
         y left, z up. The base floats on two world-aligned slides and a yaw hinge. -->
    <body name="base" pos="0 0 0" childclass="youbot">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <joint name="base_y" type="slide" axis="0 1 0"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0.084" mass="22" diaginertia="0.256 0.614 0.833"/>
      <site name="base_frame" pos="0 0 0" size="0.02" rgba="0 1 0 1"/>

      <!-- Collision box 0.57 x 0.36 x 0.10, centre 0.084 above the floor (bottom at 0.034).
           Drawn invisible; the chassis below draws the same volume with wheel cut-outs. -->
      <geom name="base_collision" class="youbot_collision" type="box" size="0.285 0.18 0.05"
            pos="0 0 0.084" rgba="1 0.5 0.1 0"/>
      <geom name="chassis_core" type="box" size="0.285 0.125 0.041" pos="0 0 0.075"
            rgba="1 0.45 0.05 1"/>
      <geom name="chassis_top" type="box" size="0.285 0.18 0.012" pos="0 0 0.122"
            rgba="1 0.5 0.08 1"/>
      <geom name="chassis_deck" type="box" size="0.24 0.14 0.002" pos="0 0 0.1355"
            rgba="0.2 0.2 0.2 1"/>
      <geom name="bumper_front" type="box" size="0.008 0.12 0.025" pos="0.279 0 0.07"
            rgba="0.1 0.1 0.1 1"/>
      <geom name="bumper_rear" type="box" size="0.008 0.12 0.025" pos="-0.279 0 0.07"
            rgba="0.1 0.1 0.1 1"/>

      <!-- Hokuyo on the front of the deck; scan plane 0.15 m above the floor. -->
      <geom name="lidar_body" type="cylinder" size="0.025 0.018" pos="0.25 0 0.152"
            rgba="0.12 0.12 0.12 1"/>
      <geom name="lidar_cap" type="cylinder" size="0.02 0.004" pos="0.25 0 0.174"
            rgba="1 0.5 0.08 1"/>
      <site name="lidar" pos="0.25 0 0.15" size="0.012" rgba="0 0.6 1 1"/>

      <!-- Arm mount: arm frame at (0.143, 0, 0.046) from the base box centre. -->
      <geom name="arm_mount_plate" type="box" size="0.075 0.06 0.005" pos="0.155 0 0.139"/>
      <geom name="arm_link0" type="cylinder" size="0.058 0.032" pos="0.167 0 0.176"
            rgba="0.5 0.5 0.52 1"/>
      <site name="arm_mount" pos="0.143 0 0.130" size="0.01" rgba="1 1 0 1"/>

      <!-- Depth-sensor mast at the rear. -->
      <geom name="mast" type="cylinder" size="0.012 0.073" pos="-0.2 0 0.207"
            rgba="0.25 0.25 0.25 1"/>

      <!-- Wheels: kinematic, visual only; a positive angle rolls the wheel forward. -->
      <body name="wheel_fl" pos="0.228 0.158 0.0475">
        <joint name="wheel_fl" class="youbot_wheel"/>
        <inertial pos="0 0 0" mass="0.4" diaginertia="0.00031 0.00045 0.00031"/>
        <geom name="wheel_fl_tyre" type="cylinder" size="0.0475 0.025" zaxis="0 1 0"
              rgba="0.08 0.08 0.08 1"/>
        <geom name="wheel_fl_hub" type="cylinder" size="0.022 0.0265" zaxis="0 1 0"
              rgba="0.55 0.55 0.57 1"/>
        <geom name="wheel_fl_mark" type="box" size="0.042 0.0262 0.005"
              rgba="0.35 0.35 0.37 1"/>
      </body>
      <body name="wheel_fr" pos="0.228 -0.158 0.0475">
        <joint name="wheel_fr" class="youbot_wheel"/>
        <inertial pos="0 0 0" mass="0.4" diaginertia="0.00031 0.00045 0.00031"/>
        <geom name="wheel_fr_tyre" type="cylinder" size="0.0475 0.025" zaxis="0 1 0"
              rgba="0.08 0.08 0.08 1"/>
        <geom name="wheel_fr_hub" type="cylinder" size="0.022 0.0265" zaxis="0 1 0"
              rgba="0.55 0.55 0.57 1"/>
        <geom name="wheel_fr_mark" type="box" size="0.042 0.0262 0.005"
              rgba="0.35 0.35 0.37 1"/>
      </body>
      <body name="wheel_rl" pos="-0.228 0.158 0.0475">
        <joint name="wheel_rl" class="youbot_wheel"/>
        <inertial pos="0 0 0" mass="0.4" diaginertia="0.00031 0.00045 0.00031"/>
        <geom name="wheel_rl_tyre" type="cylinder" size="0.0475 0.025" zaxis="0 1 0"
              rgba="0.08 0.08 0.08 1"/>
        <geom name="wheel_rl_hub" type="cylinder" size="0.022 0.0265" zaxis="0 1 0"
              rgba="0.55 0.55 0.57 1"/>
        <geom name="wheel_rl_mark" type="box" size="0.042 0.0262 0.005"
              rgba="0.35 0.35 0.37 1"/>
      </body>
      <body name="wheel_rr" pos="-0.228 -0.158 0.0475">
        <joint name="wheel_rr" class="youbot_wheel"/>
        <inertial pos="0 0 0" mass="0.4" diaginertia="0.00031 0.00045 0.00031"/>
        <geom name="wheel_rr_tyre" type="cylinder" size="0.0475 0.025" zaxis="0 1 0"
              rgba="0.08 0.08 0.08 1"/>
        <geom name="wheel_rr_hub" type="cylinder" size="0.022 0.0265" zaxis="0 1 0"
              rgba="0.55 0.55 0.57 1"/>
        <geom name="wheel_rr_mark" type="box" size="0.042 0.0262 0.005"
              rgba="0.35 0.35 0.37 1"/>
      </body>

      <!-- Depth-sensor casing: pans about z; camera looks along the site's x axis. -->
      <body name="casing" pos="-0.2 0 0.28">
        <joint name="casing_pan" type="hinge" axis="0 0 1" limited="true"
               range="-3.14159265 3.14159265" damping="0.02" armature="0.01"/>
        <inertial pos="0 0 0.025" mass="0.2" diaginertia="0.0003 0.0002 0.0003"/>
        <geom name="casing_box" type="box" size="0.03 0.065 0.025" pos="0 0 0.025"
              rgba="0.15 0.15 0.17 1"/>
        <geom name="casing_lens" type="cylinder" size="0.012 0.004" pos="0.032 0.03 0.025"
              zaxis="1 0 0" rgba="0.1 0.3 0.8 1"/>
        <geom name="casing_emitter" type="cylinder" size="0.008 0.004" pos="0.032 -0.03 0.025"
              zaxis="1 0 0" rgba="0.6 0.1 0.1 1"/>
        <site name="depth_camera" pos="0.034 0 0.025" size="0.01" rgba="0 0.6 1 1"/>
      </body>

      <!-- Arm. Zero pose: j2..j4 straight up ("candle"), j1 facing forward. Pitch joints
           turn about +y, so positive j2/j3/j4 lean the arm forward (+x). -->
      <body name="arm_link_1" pos="0.167 0 0.226">
        <joint name="arm_j1" class="youbot_arm_joint" axis="0 0 1" range="-2.94961 2.94961"
               armature="0.2" damping="6"/>
        <inertial pos="0.01 0 0" mass="1.2" diaginertia="0.003 0.003 0.003"/>
        <geom name="arm_link1_turret" type="cylinder" size="0.055 0.02" pos="0 0 -0.006"
              rgba="0.62 0.62 0.64 1"/>
        <geom name="arm_link1_shoulder" type="box" size="0.03 0.045 0.022" pos="0.02 0 0.012"
              rgba="0.62 0.62 0.64 1"/>
        <geom name="arm_j2_housing" type="cylinder" size="0.042 0.052" pos="0.033 0 0.019"
              zaxis="0 1 0" rgba="0.3 0.3 0.32 1"/>

        <body name="arm_link_2" pos="0.033 0 0.019">
          <joint name="arm_j2" class="youbot_arm_joint" axis="0 1 0" range="-1.13446 1.5708"
                 armature="0.2" damping="6"/>
          <inertial pos="0 0 0.0775" mass="0.8" diaginertia="0.0018 0.0018 0.0005"/>
          <geom name="arm_link2" type="box" size="0.028 0.034 0.0775" pos="0 0 0.0775"
                rgba="0.68 0.68 0.7 1"/>
          <geom name="arm_j3_housing" type="cylinder" size="0.036 0.042" pos="0 0 0.155"
                zaxis="0 1 0" rgba="0.3 0.3 0.32 1"/>

          <body name="arm_link_3" pos="0 0 0.155">
            <joint name="arm_j3" class="youbot_arm_joint" axis="0 1 0" range="-2.54818 2.63545"
                   armature="0.1" damping="4"/>
            <inertial pos="0 0 0.0675" mass="0.6" diaginertia="0.001 0.001 0.0003"/>
            <geom name="arm_link3" type="box" size="0.024 0.03 0.0675" pos="0 0 0.0675"
                  rgba="0.68 0.68 0.7 1"/>
            <geom name="arm_j4_housing" type="cylinder" size="0.031 0.036" pos="0 0 0.135"
                  zaxis="0 1 0" rgba="0.3 0.3 0.32 1"/>

            <body name="arm_link_4" pos="0 0 0.135">
              <joint name="arm_j4" class="youbot_arm_joint" axis="0 1 0" range="-1.78896 1.78896"
                     armature="0.05" damping="1.3"/>
              <inertial pos="0 0 0.065" mass="0.5" diaginertia="0.0008 0.0008 0.0002"/>
              <geom name="arm_link4" type="box" size="0.022 0.026 0.05" pos="0 0 0.05"
                    rgba="0.68 0.68 0.7 1"/>
              <geom name="arm_j5_motor" type="cylinder" size="0.028 0.015" pos="-0.002 0 0.112"
                    rgba="0.3 0.3 0.32 1"/>

              <!-- Gripper: the palm turns with j5 (roll about the link axis). Fingers close
                   along the palm's y axis; each finger's position is measured from closed. -->
              <body name="gripper_palm" pos="-0.002 0 0.130">
                <joint name="arm_j5" class="youbot_arm_joint" axis="0 0 1"
                       range="-2.92343 2.92343" armature="0.01" damping="0.6"/>
                <inertial pos="0 0 0.015" mass="0.3" diaginertia="0.0004 0.0002 0.0004"/>
                <geom name="gripper_wrist" type="cylinder" size="0.026 0.003" pos="0 0 0.003"
                      rgba="0.45 0.45 0.47 1"/>
                <geom name="gripper_palm" class="youbot_collision" type="box"
                      size="0.022 0.058 0.012" pos="0 0 0.018" rgba="0.2 0.2 0.22 1"/>
                <site name="grasp_center" pos="0 0 0.0575" size="0.006" rgba="1 0 1 1"/>

                <body name="finger_left" pos="0 0.001 0.03">
                  <joint name="finger_left" type="slide" axis="0 1 0" limited="true"
                         range="0 0.04" damping="150" armature="0.02"/>
                  <inertial pos="0 0.005 0.0275" mass="0.03" diaginertia="1e-5 1e-5 1e-5"/>
                  <geom name="finger_left_pad" class="youbot_pad" type="box"
                        size="0.011 0.005 0.0225" pos="0 0.005 0.0275"/>
                </body>
                <body name="finger_right" pos="0 -0.001 0.03">
                  <joint name="finger_right" type="slide" axis="0 -1 0" limited="true"
                         range="0 0.04" damping="150" armature="0.02"/>
                  <inertial pos="0 -0.005 0.0275" mass="0.03" diaginertia="1e-5 1e-5 1e-5"/>
                  <geom name="finger_right_pad" class="youbot_pad" type="box"
                        size="0.011 0.005 0.0225" pos="0 -0.005 0.0275"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- Base: world-frame velocity servos (the World rotates base-frame commands). -->
    <velocity ctrllimited="true" forcelimited="true" name="base_vx" joint="base_x" kv="1500" ctrlrange="-1 1" forcerange="-600 600"/>
    <velocity ctrllimited="true" forcelimited="true" name="base_vy" joint="base_y" kv="1500" ctrlrange="-1 1" forcerange="-600 600"/>
    <velocity ctrllimited="true" forcelimited="true" name="base_vyaw" joint="base_yaw" kv="100" ctrlrange="-2.5 2.5"
              forcerange="-80 80"/>

    <!-- Arm: PD position servos, force = kp (ctrl - q) - kv qdot, clamped to the effort. -->
    <general ctrllimited="true" forcelimited="true" name="arm_j1" joint="arm_j1" biastype="affine" gainprm="300" biasprm="0 -300 -24"
             ctrlrange="-2.94961 2.94961" forcerange="-9.5 9.5"/>
    <general ctrllimited="true" forcelimited="true" name="arm_j2" joint="arm_j2" biastype="affine" gainprm="1000" biasprm="0 -1000 -40"
             ctrlrange="-1.13446 1.5708" forcerange="-9.5 9.5"/>
    <general ctrllimited="true" forcelimited="true" name="arm_j3" joint="arm_j3" biastype="affine" gainprm="600" biasprm="0 -600 -18"
             ctrlrange="-2.54818 2.63545" forcerange="-6 6"/>
    <general ctrllimited="true" forcelimited="true" name="arm_j4" joint="arm_j4" biastype="affine" gainprm="300" biasprm="0 -300 -8"
             ctrlrange="-1.78896 1.78896" forcerange="-2 2"/>
    <general ctrllimited="true" forcelimited="true" name="arm_j5" joint="arm_j5" biastype="affine" gainprm="30" biasprm="0 -30 -1.1"
             ctrlrange="-2.92343 2.92343" forcerange="-1 1"/>

    <!-- Fingers: position servos; ctrl 0 = closed, 0.04 = open. The force limit bounds the
         squeeze on an object. -->
    <general ctrllimited="true" forcelimited="true" name="finger_left" joint="finger_left" biastype="affine" gainprm="1000"
             biasprm="0 -1000 0" ctrlrange="0 0.04" forcerange="-15 15"/>
    <general ctrllimited="true" forcelimited="true" name="finger_right" joint="finger_right" biastype="affine" gainprm="1000"
             biasprm="0 -1000 0" ctrlrange="0 0.04" forcerange="-15 15"/>

    <general ctrllimited="true" forcelimited="true" name="casing_pan" joint="casing_pan" biastype="affine" gainprm="5"
             biasprm="0 -5 -0.4" ctrlrange="-3.14159265 3.14159265" forcerange="-2 2"/>
  </actuator>
</mujoco>
