<mujoco model="somabot work cell">
  <!--
    The work cell: the table the arm stands on, lights and cameras, and the arm
    (scorbot_er_vplus.xml). Lengths in m, angles in degrees. somabot.sim.model adds a
    scene's parts (free bodies, class "part") and fixtures (boxes, class "fixture") with
    MjSpec, and the parts' poses to the home keyframe.

    Collision bits: parts (1) touch everything; the table and fixtures (2) touch parts and
    the arm (4 gripper, 8 other links).
  -->
  <!-- Bodies at rest sleep (MuJoCo's island sleeping): a resting part costs nothing until
       a moving body touches it. Below 1e-5 m/s, rad/s a body counts as at rest; MuJoCo's
       default 1e-3 freezes a part set down before it has quite settled (0.2 deg). -->
  <option sleep_tolerance="1e-05">
    <flag sleep="enable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720" azimuth="150" elevation="-25"/>
    <quality shadowsize="0"/>
  </visual>

  <default>
    <!-- Parts: one box per unit cell, held by contact friction only (no weld). A part's
         density and sliding friction come from its scene (default 1000 kg/m^3, 1.0). -->
    <default class="part">
      <geom type="box" contype="1" conaffinity="1" group="0" condim="3" solref="0.01 1"/>
      <!-- The arrow of the paper's Fig. 2 on the marked cell's +X face: visual only. -->
      <default class="marking">
        <geom type="box" contype="0" conaffinity="0" group="0" density="0" rgba="0.75 0.05 0.05 1"/>
      </default>
    </default>
    <default class="fixture">
      <geom type="box" contype="2" conaffinity="13" group="0" friction="0.8 0.005 0.0001"
            rgba="0.55 0.6 0.65 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0.3 0 1.5" dir="0 0 -1" directional="true" castshadow="false"/>
    <camera name="overview" pos="0.8 -0.7 0.55" xyaxes="0.759 0.651 0 -0.259 0.302 0.917"/>
    <!-- Looking at the interim place (somabot.workcell.INTERIM_X = 0.33) from 0.12 beyond. -->
    <camera name="interim" pos="0.45 -0.16 0.15" xyaxes="0.8 0.6 0 -0.268 0.358 0.894"/>
    <!-- The table top at z = 0 (somabot.workcell TABLE_TOP, TABLE_X_MM -300..800,
         TABLE_Y_MM -600..600), 0.04 thick. -->
    <geom name="table" class="fixture" pos="0.25 0 -0.02" size="0.55 0.6 0.02"
          rgba="0.8 0.8 0.78 1"/>
  </worldbody>

  <include file="scorbot_er_vplus.xml"/>
</mujoco>
