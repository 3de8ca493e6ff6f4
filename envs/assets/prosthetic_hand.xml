<!--
  Single-DOF three-fingered prosthetic hand holding a cup (prosgrasp).

  Frame: z up, the grasp axis is x. The thumb (one actuated slide, the hand's only DOF)
  closes along +x against two fixed fingers. The cup has a free joint; its origin is
  its centre of mass, at the height of the pads.

  The pad-cup interface (silicone compliance, Stribeck friction, the FSR under the thumb
  pad) is NOT a MuJoCo contact: envs/interface.py computes it every physics step and
  applies it through xfrc_applied / qfrc_applied (see that module for why).  The geoms
  here are visual (the default class gives them contype = conaffinity = 0), except one
  MuJoCo contact pair: the cup (contype 2) and the table under it (conaffinity 2), which
  stops a dropped cup.  The table's top is 50 mm below the cup's bottom at the start
  (envs/hand_model.py, TABLE_GAP_M, says why), so a cup that is not dropped never comes near
  it and its trial is the same as without one.  Masses, inertia, taper and stiffness
  are set per trial from Python (envs/hand_model.py); the numbers below are the nominal
  plastic cup, group d of the weight paper's Table I.

  Cup mesh: straight wall (the cups taper 0.75, 6 and 4 deg at the pads in the physics:
  metal, plastic, paper), radius 35 mm, 100 mm tall; a taper changes the physics, not this
  picture.
-->
<mujoco model="prosthetic_hand">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0002" integrator="Euler" gravity="0 0 -9.81"/>

  <default>
    <!-- Visual only: no geom collides, except the cup's and the table's, which say so. -->
    <geom contype="0" conaffinity="0"/>
  </default>

  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <mesh name="cup_mesh" vertex="0.03500 0.00000 -0.050  0.03381 0.00906 -0.050  0.03031 0.01750 -0.050  0.02475 0.02475 -0.050  0.01750 0.03031 -0.050  0.00906 0.03381 -0.050  0.00000 0.03500 -0.050  -0.00906 0.03381 -0.050  -0.01750 0.03031 -0.050  -0.02475 0.02475 -0.050  -0.03031 0.01750 -0.050  -0.03381 0.00906 -0.050  -0.03500 0.00000 -0.050  -0.03381 -0.00906 -0.050  -0.03031 -0.01750 -0.050  -0.02475 -0.02475 -0.050  -0.01750 -0.03031 -0.050  -0.00906 -0.03381 -0.050  -0.00000 -0.03500 -0.050  0.00906 -0.03381 -0.050  0.01750 -0.03031 -0.050  0.02475 -0.02475 -0.050  0.03031 -0.01750 -0.050  0.03381 -0.00906 -0.050  0.03500 0.00000 0.050  0.03381 0.00906 0.050  0.03031 0.01750 0.050  0.02475 0.02475 0.050  0.01750 0.03031 0.050  0.00906 0.03381 0.050  0.00000 0.03500 0.050  -0.00906 0.03381 0.050  -0.01750 0.03031 0.050  -0.02475 0.02475 0.050  -0.03031 0.01750 0.050  -0.03381 0.00906 0.050  -0.03500 0.00000 0.050  -0.03381 -0.00906 0.050  -0.03031 -0.01750 0.050  -0.02475 -0.02475 0.050  -0.01750 -0.03031 0.050  -0.00906 -0.03381 0.050  -0.00000 -0.03500 0.050  0.00906 -0.03381 0.050  0.01750 -0.03031 0.050  0.02475 -0.02475 0.050  0.03031 -0.01750 0.050  0.03381 -0.00906 0.050"/>
    <material name="skin" rgba="0.85 0.72 0.62 1"/>
    <material name="silicone" rgba="0.30 0.30 0.32 1"/>
    <material name="steel" rgba="0.6 0.6 0.65 1"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.9 0.9 0.9" rgb2="0.8 0.8 0.8" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="table" rgba="0.55 0.42 0.30 1"/>
  </asset>

  <worldbody>
    <light pos="0.2 -0.3 0.6" dir="-0.3 0.5 -1"/>
    <geom name="floor" type="plane" size="0.5 0.5 0.01" pos="0 0 -0.25" material="floor"/>
    <!-- The table: its top at z = -0.100, 50 mm below the cup's bottom (-0.050) and 10 mm
         below the hand's lowest part (the middle finger's tip, -0.090).  It touches only the
         cup (conaffinity 2 against the cup's contype 2); a stiff contact (solref 5 ms) lets a
         resting cup sink a fraction of a millimetre.  envs/hand_model.py places it from
         TABLE_GAP_M. -->
    <geom name="table" type="box" size="0.15 0.15 0.01" pos="0 0 -0.110" material="table" contype="0" conaffinity="2" solref="0.005 1"/>
    <camera name="side" pos="0.0 -0.45 0.05" xyaxes="1 0 0 0 0.2 1"/>

    <body name="palm" pos="0 0 -0.07">
      <geom name="palm" type="box" size="0.05 0.03 0.012" material="skin"/>
    </body>

    <body name="finger_1" pos="0.0463 0 0.012">
      <geom name="finger_1" type="capsule" fromto="0.004 0 -0.07 0.0 0 0.01" size="0.008" material="skin"/>
      <site name="finger_1_pad" pos="-0.0100 0 0" size="0.003" rgba="0.3 0.3 0.3 1"/>
    </body>
    <body name="finger_2" pos="0.0437 0 -0.012">
      <geom name="finger_2" type="capsule" fromto="0.004 0 -0.07 0.0 0 0.01" size="0.008" material="skin"/>
      <site name="finger_2_pad" pos="-0.0100 0 0" size="0.003" rgba="0.3 0.3 0.3 1"/>
    </body>

    <body name="thumb" pos="-0.045 0 0">
      <!-- The thumb's flexion is lumped into a slide along the grasp axis. Its armature is
           the motor rotor inertia reflected through the gear and the thumb lever, its damping
           the motor's back-EMF (envs/hand_model.py sets both from MotorParameters). -->
      <joint name="thumb_flexion" type="slide" axis="1 0 0" range="-0.02 0.02" armature="2.67" damping="435.6"/>
      <geom name="thumb" type="capsule" fromto="-0.004 0 -0.07 0.0 0 0.01" size="0.009" mass="0.03" material="skin"/>
      <geom name="thumb_pad" type="box" pos="0.006 0 0" size="0.003 0.008 0.012" mass="0.002" material="silicone"/>
      <site name="thumb_pad" pos="0.010 0 0" size="0.003" rgba="0.9 0.2 0.2 1"/>
    </body>

    <body name="cup" pos="0 0 0">
      <freejoint name="cup_free"/>
      <inertial pos="0 0 0" mass="0.235" diaginertia="0.000345 0.000345 0.000288"/>
      <geom name="cup" type="mesh" mesh="cup_mesh" rgba="0.25 0.55 0.85 0.85" mass="0" contype="2" conaffinity="0"/>
      <site name="cup_rim" pos="0 0 0.05" size="0.004" rgba="1 1 0 1"/>
    </body>

    <body name="striker" mocap="true" pos="0 0 0.09">
      <geom name="striker" type="cylinder" size="0.006 0.03" material="steel"/>
    </body>
  </worldbody>

  <actuator>
    <!-- Armature voltage in volts. act is the armature current's lag (tau_e = L/R);
         force on the thumb = gain * act, limited by the motor's torque limit. -->
    <general name="motor" joint="thumb_flexion" dyntype="filterexact" dynprm="0.0004"
             gainprm="9.333" ctrlrange="-24 24" forcerange="-40 40"/>
  </actuator>
</mujoco>
