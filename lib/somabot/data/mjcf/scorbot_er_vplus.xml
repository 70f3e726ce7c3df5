<mujoco model="scorbot_er_vplus">
  <!--
    SCORBOT-ER Vplus-like 5-DOF arm with a two-finger parallel gripper, built from
    primitives in the style of mujoco_menagerie. Lengths in m, angles in degrees.
    Every body frame is parallel to the world frame at the zero joint configuration (the
    arm stretched out horizontally along +X); the base axis is the world Z axis.

    Sources:
    [manual] Eshed Robotec / Intelitek, SCORBOT-ER Vplus User's Manual, Specifications:
             link lengths d1 = 349, a1 = 16, a2 = a3 = 221 mm, the joint ranges and the
             gripper opening (somabot.robot.kinematics D1 A1 A2 A3 LIMITS GRIPPER_MAX).
    [hand]   this model's hand, fingers shorter than a cube: wrist pitch axis to the
             finger tips 0.145, to the TCP between the pads 0.138 (kinematics D5, TCP).
    [dxl]    the motors' peak torque, the stall torque at 12 V ROBOTIS publishes for its
             DYNAMIXEL-X servos (docs/robot.md, "Torque limits"):
             XM540-W270, 10.6 N m (gear 272.5:1, 4.4 A, 2.409 N m/A) at base, shoulder,
             elbow (emanual.robotis.com/docs/en/dxl/x/xm540-w270); XM540-W150, 7.3 N m
             (gear 152.3:1, 4.4 A, 1.659 N m/A) at pitch and roll (.../xm540-w150).
             Gravity compensation goes through the motors (actuatorgravcomp), so the
             holding of the links' weight counts against these limits.
    [tuned]  values of this simulation, not of the real arm: masses and inertias of the
             links, servo gains (kp, kv, armature), the grip force, the grasp physics
             (docs/robot.md, "The MJCF model").
    A test (tests/sim/test_model.py) checks the [manual] and [hand] values against
    somabot.robot.kinematics and somabot.workcell.
  -->
  <compiler angle="degree" autolimits="true"/>

  <!-- What grasps small boxes stably on a CPU [tuned]: implicitfast, elliptic friction
       cones, impratio 10, a 1 ms step. -->
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="arm">
      <joint damping="1"/>
      <!-- Visual geoms (group 2) never collide and weigh nothing; the links' masses are
           their inertials. -->
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" rgba="0.9 0.55 0.1 1"/>
      </default>
      <!-- Collision bits: the gripper (4) and the other links (8) touch parts (1), the
           table and fixtures (2), not each other (the run tells when the arm hits the
           table). -->
      <default class="collision">
        <geom type="box" contype="8" conaffinity="1" group="3" density="0" rgba="0.5 0.5 0.9 0.4"/>
      </default>
      <!-- Finger pads [tuned]: narrower than a cube, condim 4, a 1 ms solref: the
           stiffest contact MuJoCo takes at the assembly's 0.5 ms step (twice the step;
           somabot.pipeline.execute.ASSEMBLY_TIMESTEP). At this file's 1 ms step MuJoCo
           raises it to 2 ms. At 4 ms a held part crept 0.7 mm along the pads' faces in
           a carry (docs/robot.md, "Margins"). -->
      <default class="pad">
        <geom type="box" contype="4" conaffinity="1" group="3" density="0" condim="4" priority="1"
              solref="0.001 1" friction="1.2 0.01 0.0002" rgba="0.1 0.1 0.1 1"/>
      </default>
      <!-- Each finger slides half the opening, 0.075 m between the pads [manual]. -->
      <default class="finger">
        <joint type="slide" range="0 0.0375" damping="2" armature="0.01"/>
      </default>
      <!-- Position servos [tuned], force-limited to the motor's torque [dxl]. -->
      <default class="motor">
        <position forcelimited="true"/>
      </default>
    </default>
  </default>

  <worldbody>
    <geom name="foot" class="visual" type="cylinder" pos="0 0 0.015" size="0.1 0.015"
          rgba="0.3 0.3 0.3 1"/>

    <body name="base" gravcomp="1">
      <inertial pos="0 0 0.18" mass="4" diaginertia="0.05 0.05 0.02"/>
      <!-- range [manual]; torque 10.6 [dxl] -->
      <joint name="base" class="arm" axis="0 0 1" range="-155 155"
             armature="0.5" actuatorgravcomp="true" actuatorfrcrange="-10.6 10.6"/>
      <geom class="visual" type="cylinder" pos="0 0 0.17" size="0.06 0.14"/>
      <geom class="visual" pos="0.016 0 0.349" size="0.045 0.065 0.045"/>
      <!-- shoulder axis a1 = 0.016 ahead of the base axis, d1 = 0.349 up [manual] -->
      <body name="upper_arm" pos="0.016 0 0.349" gravcomp="1">
        <inertial pos="0.1105 0 0" mass="1.0" diaginertia="0.0005 0.005 0.005"/>
        <joint name="shoulder" class="arm" axis="0 -1 0" range="-35 130"
               armature="0.5" actuatorgravcomp="true" actuatorfrcrange="-10.6 10.6"/>
        <geom class="visual" pos="0.1105 0 0" size="0.1105 0.03 0.028"/>
        <geom class="collision" type="capsule" fromto="0.03 0 0 0.191 0 0" size="0.03"/>
        <!-- upper arm a2 = 0.221 [manual] -->
        <body name="forearm" pos="0.221 0 0" gravcomp="1">
          <inertial pos="0.1105 0 0" mass="0.8" diaginertia="0.0004 0.004 0.004"/>
          <joint name="elbow" class="arm" axis="0 1 0" range="-60 100"
                 armature="0.3" actuatorgravcomp="true" actuatorfrcrange="-10.6 10.6"/>
          <geom class="visual" type="cylinder" size="0.035 0.04" euler="90 0 0"
                rgba="0.3 0.3 0.3 1"/>
          <geom class="visual" pos="0.1105 0 0" size="0.1105 0.024 0.024"/>
          <geom class="collision" type="capsule" fromto="0.04 0 0 0.186 0 0" size="0.024"/>
          <!-- forearm a3 = 0.221 [manual] -->
          <body name="wrist" pos="0.221 0 0" gravcomp="1">
            <inertial pos="0 0 0" mass="0.3" diaginertia="0.0002 0.0002 0.0002"/>
            <!-- pitch and roll: torque 7.3 [dxl] -->
            <joint name="pitch" class="arm" axis="0 1 0" range="-130 130"
                   armature="0.05" actuatorgravcomp="true" actuatorfrcrange="-7.3 7.3"/>
            <geom class="visual" type="cylinder" size="0.025 0.03" euler="90 0 0"
                  rgba="0.3 0.3 0.3 1"/>
            <geom class="collision" type="cylinder" size="0.025 0.03" euler="90 0 0"/>
            <!-- The hand [hand]: palm from 0.030 to 0.085 along the approach axis. -->
            <body name="hand" gravcomp="1">
              <inertial pos="0.0575 0 0" mass="0.4" diaginertia="0.0003 0.0003 0.0003"/>
              <!-- roll a little past +-180 so that XX2 can end at 180 -->
              <joint name="roll" class="arm" axis="-1 0 0" range="-185 185"
                     armature="0.02" actuatorgravcomp="true" actuatorfrcrange="-7.3 7.3"/>
              <geom class="visual" type="cylinder" fromto="0.022 0 0 0.03 0 0" size="0.02"
                    rgba="0.3 0.3 0.3 1"/>
              <geom class="visual" pos="0.0575 0 0" size="0.0275 0.05 0.018"/>
              <geom name="palm" class="collision" pos="0.0575 0 0" size="0.0275 0.05 0.018"
                    contype="4"/>
              <!-- TCP 0.138 and finger tips 0.145 from the pitch axis [hand] -->
              <site name="tcp" pos="0.138 0 0" euler="0 90 0" size="0.003" rgba="0 1 0 1"
                    group="5"/>
              <site name="fingertips" pos="0.145 0 0" size="0.002" rgba="0 0 1 1" group="5"/>
              <!-- Fingers from the palm (0.085) to the tips (0.145); pads centred 2 mm
                   short of the TCP, 18 x 12 mm. -->
              <body name="finger_left" gravcomp="1">
                <inertial pos="0.115 0.007 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
                <joint name="finger_left" class="finger" axis="0 1 0"/>
                <geom class="visual" size="0.03 0.004 0.007" pos="0.115 0.007 0"
                      rgba="0.25 0.25 0.28 1"/>
                <geom name="finger_left_body" class="collision" size="0.03 0.004 0.007"
                      pos="0.115 0.007 0" contype="4"/>
                <geom name="finger_left_pad" class="pad" size="0.009 0.0015 0.006"
                      pos="0.136 0.0015 0"/>
              </body>
              <body name="finger_right" gravcomp="1">
                <inertial pos="0.115 -0.007 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
                <joint name="finger_right" class="finger" axis="0 -1 0"/>
                <geom class="visual" size="0.03 0.004 0.007" pos="0.115 -0.007 0"
                      rgba="0.25 0.25 0.28 1"/>
                <geom name="finger_right_body" class="collision" size="0.03 0.004 0.007"
                      pos="0.115 -0.007 0" contype="4"/>
                <geom name="finger_right_pad" class="pad" size="0.009 0.0015 0.006"
                      pos="0.136 -0.0015 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="opening">
      <joint joint="finger_left" coef="1"/>
      <joint joint="finger_right" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- The fingers move together, as on a rack-and-pinion parallel gripper. -->
    <joint name="fingers" joint1="finger_right" joint2="finger_left" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <!-- kp (N m/rad), kv (N m s/rad) [tuned]; forcerange the motor's torque [dxl] -->
    <position name="base" class="motor" joint="base" kp="800" kv="60" forcerange="-10.6 10.6"/>
    <position name="shoulder" class="motor" joint="shoulder" kp="1000" kv="60"
              forcerange="-10.6 10.6"/>
    <position name="elbow" class="motor" joint="elbow" kp="600" kv="40" forcerange="-10.6 10.6"/>
    <position name="pitch" class="motor" joint="pitch" kp="150" kv="8" forcerange="-7.3 7.3"/>
    <position name="roll" class="motor" joint="roll" kp="60" kv="3" forcerange="-7.3 7.3"/>
    <!-- On the tendon opening = q_left + q_right, 0 to 0.075 [manual]; at most 6 N per
         finger [tuned]: a close is commanded past the part's faces and this stops it. -->
    <position name="gripper" tendon="opening" kp="400" kv="8" ctrlrange="0 0.075"
              forcerange="-6 6"/>
  </actuator>

  <keyframe>
    <!-- somabot.workcell.HOME, (0, 60, 80, 70, 0) deg in rad: the gripper pointing down
         above the interim place; fingers open. -->
    <key name="home" qpos="0 1.0472 1.39626 1.22173 0 0.0375 0.0375"
         ctrl="0 1.0472 1.39626 1.22173 0 0.075"/>
  </keyframe>
</mujoco>
