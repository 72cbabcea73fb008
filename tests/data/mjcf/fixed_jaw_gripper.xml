<!-- A five-joint arm ending in a gripper whose fixed jaw is geometry on the gripper body itself
     (as the TRS SO-ARM100): one moving jaw on a hinge about x closes towards it. -->
<mujoco model="so arm like">
  <default>
    <geom type="capsule" size="0.01 0.03"/>
  </default>
  <worldbody>
    <body name="base">
      <geom type="cylinder" size="0.03 0.01"/>
      <body name="shoulder" pos="0 0 0.02">
        <joint name="shoulder_pan" axis="0 0 1"/>
        <geom pos="0 0 0.03"/>
        <body name="upper_arm" pos="0 0 0.06">
          <joint name="shoulder_lift" axis="1 0 0"/>
          <geom pos="0 0 0.03"/>
          <body name="lower_arm" pos="0 0 0.06">
            <joint name="elbow_flex" axis="1 0 0"/>
            <geom pos="0 0 0.03"/>
            <body name="wrist" pos="0 0 0.06">
              <joint name="wrist_flex" axis="1 0 0"/>
              <geom pos="0 0 0.02"/>
              <body name="Fixed_Jaw" pos="0 0 0.04">
                <joint name="wrist_roll" axis="0 0 1"/>
                <geom name="gripper_housing" type="box" size="0.02 0.02 0.015"/>
                <geom name="fixed_jaw_pad" type="box" size="0.01 0.003 0.025" pos="0 -0.02 0.04"/>
                <body name="Moving_Jaw" pos="0 0.02 0.015">
                  <joint name="jaw" axis="1 0 0" range="-0.1 1.2"/>
                  <geom type="box" size="0.01 0.003 0.025" pos="0 0 0.025"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="shoulder_pan" kp="50"/>
    <position joint="shoulder_lift" kp="50"/>
    <position joint="elbow_flex" kp="50"/>
    <position joint="wrist_flex" kp="20"/>
    <position joint="wrist_roll" kp="20"/>
    <position name="gripper" joint="jaw" kp="10"/>
  </actuator>
</mujoco>
