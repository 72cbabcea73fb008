<!-- A small two-finger hand with a force sensor in each fingertip (tests of the articulated
     backend reading a model's own sensors). Each finger: a side joint and three flexion joints. -->
<mujoco model="two_finger_hand">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint damping="0.05" axis="0 1 0" range="-0.2 1.6"/>
    <geom type="capsule" size="0.009" density="1000"/>
    <position kp="2" forcerange="-1 1"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.02 0.04 0.01"/>
      <body name="a_base" pos="0 0.02 -0.01">
        <joint name="a0" axis="1 0 0" range="-0.4 0.4"/>
        <geom fromto="0 0 0 0 0 -0.01"/>
        <body name="a_prox" pos="0 0 -0.012">
          <joint name="a1"/>
          <geom fromto="0 0 0 0 0 -0.045"/>
          <body name="a_mid" pos="0 0 -0.045">
            <joint name="a2"/>
            <geom fromto="0 0 0 0 0 -0.03"/>
            <body name="a_tip" pos="0 0 -0.03">
              <joint name="a3"/>
              <geom fromto="0 0 0 0 0 -0.02"/>
              <site name="a_sensor" pos="0 0 -0.01" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="b_base" pos="0 -0.02 -0.01">
        <joint name="b0" axis="1 0 0" range="-0.4 0.4"/>
        <geom fromto="0 0 0 0 0 -0.01"/>
        <body name="b_prox" pos="0 0 -0.012">
          <joint name="b1"/>
          <geom fromto="0 0 0 0 0 -0.045"/>
          <body name="b_mid" pos="0 0 -0.045">
            <joint name="b2"/>
            <geom fromto="0 0 0 0 0 -0.03"/>
            <body name="b_tip" pos="0 0 -0.03">
              <joint name="b3"/>
              <geom fromto="0 0 0 0 0 -0.02"/>
              <site name="b_sensor" pos="0 0 -0.01" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="a0"/> <position joint="a1"/> <position joint="a2"/> <position joint="a3"/>
    <position joint="b0"/> <position joint="b1"/> <position joint="b2"/> <position joint="b3"/>
  </actuator>
  <sensor>
    <force name="a_force" site="a_sensor"/>
    <force name="b_force" site="b_sensor"/>
  </sensor>
</mujoco>
