<!-- The comparable model (the yardstick of the plant's speed goal) for MuJoCo: the same bodies, masses, joints and
     shapes as benches/comparable/rapier_model.rs (firetwin's URDF dimensions). A box chassis
     with two box tracks on the ground, a 5-joint arm held by position servos. No conveyor:
     MuJoCo steps it bare. -->
<mujoco model="firetwin_comparable">
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81"/>
  <default>
    <geom friction="0.7 0.005 0.0001"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="500 500 0.1" contype="1" conaffinity="1"/>
    <body name="chassis" pos="0 0 0">
      <freejoint/>
      <geom type="box" pos="0 0 0.325" size="0.80 0.40 0.175" mass="300" contype="1" conaffinity="0"/>
      <geom type="box" pos="0 0.525 0.20" size="0.80 0.125 0.20" mass="45" contype="1" conaffinity="0"/>
      <geom type="box" pos="0 -0.525 0.20" size="0.80 0.125 0.20" mass="45" contype="1" conaffinity="0"/>
      <body name="link_1" pos="0 0 0.50">
        <joint name="joint_a" type="hinge" axis="0 0 1"/>
        <geom type="box" pos="0 0 0.10" size="0.22 0.22 0.10" mass="45" contype="1" conaffinity="0"/>
        <body name="link_2" pos="0.10 0 0.185">
          <joint name="joint_b" type="hinge" axis="0 -1 0"/>
          <geom type="box" pos="0.50 0 0" size="0.50 0.07 0.08" mass="28" contype="1" conaffinity="0"/>
          <body name="link_3" pos="1.0 0 0">
            <joint name="joint_d" type="hinge" axis="0 -1 0"/>
            <geom type="box" pos="0.85 0 0" size="0.85 0.06 0.06" mass="22" contype="1" conaffinity="0"/>
            <body name="link_4" pos="1.7 0 0">
              <joint name="joint_level" type="hinge" axis="0 -1 0"/>
              <geom type="box" pos="0.05 0 0" size="0.07 0.06 0.05" mass="4" contype="1" conaffinity="0"/>
              <body name="link_5" pos="0.10 0 0">
                <joint name="joint_g" type="hinge" axis="0 -1 0"/>
                <geom type="box" pos="0.04 0 0.05" size="0.05 0.04 0.09" mass="3" contype="1" conaffinity="0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="joint_a" kp="2e4" kv="2e3"/>
    <position joint="joint_b" kp="2e4" kv="2e3"/>
    <position joint="joint_d" kp="2e4" kv="2e3"/>
    <position joint="joint_level" kp="2e4" kv="2e3"/>
    <position joint="joint_g" kp="2e4" kv="2e3"/>
  </actuator>
</mujoco>
