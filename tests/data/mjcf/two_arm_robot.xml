<!-- Two arms of six joints on one fixed base (as ALOHA), each ending in a two-jaw gripper
     whose second jaw a joint equality mirrors. Not a hand: several candidate palms. -->
<mujoco model="dual arm">
  <default>
    <geom type="capsule" size="0.01 0.02"/>
  </default>
  <worldbody>
    <body name="table_base">
      <geom type="box" size="0.3 0.1 0.01"/>
      <body name="left_waist_link" pos="0.2 0 0.02">
        <joint name="left_waist" axis="0 0 1"/>
        <geom pos="0 0 0.03"/>
        <body name="left_shoulder_link" pos="0 0 0.06">
          <joint name="left_shoulder" axis="0 1 0"/>
          <geom pos="0 0 0.03"/>
          <body name="left_elbow_link" pos="0 0 0.06">
            <joint name="left_elbow" axis="0 1 0"/>
            <geom pos="0 0 0.03"/>
            <body name="left_forearm_roll_link" pos="0 0 0.06">
              <joint name="left_forearm_roll" axis="1 0 0"/>
              <geom pos="0 0 0.03"/>
              <body name="left_wrist_angle_link" pos="0 0 0.06">
                <joint name="left_wrist_angle" axis="0 1 0"/>
                <geom pos="0 0 0.03"/>
                <body name="left_wrist_rotate_link" pos="0 0 0.06">
                  <joint name="left_wrist_rotate" axis="1 0 0"/>
                  <geom pos="0 0 0.03"/>
                  <body name="left_gripper_link" pos="0 0 0.07">
                    <geom type="box" size="0.02 0.03 0.01"/>
                    <body name="left_left_finger" pos="0 0.015 0.02">
                      <joint name="left_left_finger" type="slide" axis="0 -1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
                    </body>
                    <body name="left_right_finger" pos="0 -0.015 0.02">
                      <joint name="left_right_finger" type="slide" axis="0 1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_waist_link" pos="-0.2 0 0.02">
        <joint name="right_waist" axis="0 0 1"/>
        <geom pos="0 0 0.03"/>
        <body name="right_shoulder_link" pos="0 0 0.06">
          <joint name="right_shoulder" axis="0 1 0"/>
          <geom pos="0 0 0.03"/>
          <body name="right_elbow_link" pos="0 0 0.06">
            <joint name="right_elbow" axis="0 1 0"/>
            <geom pos="0 0 0.03"/>
            <body name="right_forearm_roll_link" pos="0 0 0.06">
              <joint name="right_forearm_roll" axis="1 0 0"/>
              <geom pos="0 0 0.03"/>
              <body name="right_wrist_angle_link" pos="0 0 0.06">
                <joint name="right_wrist_angle" axis="0 1 0"/>
                <geom pos="0 0 0.03"/>
                <body name="right_wrist_rotate_link" pos="0 0 0.06">
                  <joint name="right_wrist_rotate" axis="1 0 0"/>
                  <geom pos="0 0 0.03"/>
                  <body name="right_gripper_link" pos="0 0 0.07">
                    <geom type="box" size="0.02 0.03 0.01"/>
                    <body name="right_left_finger" pos="0 0.015 0.02">
                      <joint name="right_left_finger" type="slide" axis="0 -1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
                    </body>
                    <body name="right_right_finger" pos="0 -0.015 0.02">
                      <joint name="right_right_finger" type="slide" axis="0 1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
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
  <equality>
    <joint joint1="left_right_finger" joint2="left_left_finger" polycoef="0 1 0 0 0"/>
    <joint joint1="right_right_finger" joint2="right_left_finger" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <position joint="left_waist" kp="20"/>
    <position joint="left_shoulder" kp="20"/>
    <position joint="left_elbow" kp="20"/>
    <position joint="left_forearm_roll" kp="20"/>
    <position joint="left_wrist_angle" kp="20"/>
    <position joint="left_wrist_rotate" kp="20"/>
    <position joint="left_left_finger" kp="20"/>
    <position joint="right_waist" kp="20"/>
    <position joint="right_shoulder" kp="20"/>
    <position joint="right_elbow" kp="20"/>
    <position joint="right_forearm_roll" kp="20"/>
    <position joint="right_wrist_angle" kp="20"/>
    <position joint="right_wrist_rotate" kp="20"/>
    <position joint="right_left_finger" kp="20"/>
  </actuator>
</mujoco>
