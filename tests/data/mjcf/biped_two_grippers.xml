<!-- A biped on a floating base: two legs of six joints (touch sensors on the feet) and a torso
     whose waist carries two arms of five joints, each ending in a two-jaw gripper. Not a hand:
     the importer must refuse it without a root body. -->
<mujoco model="biped">
  <default>
    <geom type="capsule" size="0.01 0.02"/>
  </default>
  <worldbody>
    <body name="pelvis" pos="0 0 0.8">
      <freejoint/>
      <geom type="box" size="0.05 0.08 0.03"/>
      <body name="left_hip_yaw_link" pos="0 0.05 -0.05">
        <joint name="left_hip_yaw" axis="0 0 1"/>
        <geom pos="0 0 -0.02"/>
        <body name="left_hip_roll_link" pos="0 0 -0.05">
          <joint name="left_hip_roll" axis="1 0 0"/>
          <geom pos="0 0 -0.02"/>
          <body name="left_hip_pitch_link" pos="0 0 -0.05">
            <joint name="left_hip_pitch" axis="0 1 0"/>
            <geom pos="0 0 -0.02"/>
            <body name="left_knee_link" pos="0 0 -0.05">
              <joint name="left_knee" axis="0 1 0"/>
              <geom pos="0 0 -0.02"/>
              <body name="left_ankle_pitch_link" pos="0 0 -0.05">
                <joint name="left_ankle_pitch" axis="0 1 0"/>
                <geom pos="0 0 -0.02"/>
                <body name="left_ankle_roll_link" pos="0 0 -0.05">
                  <joint name="left_ankle_roll" axis="1 0 0"/>
                  <geom pos="0 0 -0.02"/>
                  <geom name="left_foot" type="box" size="0.04 0.02 0.005" pos="0 0 -0.04"/>
                  <site name="left_sole" pos="0 0 -0.045" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.05 -0.05">
        <joint name="right_hip_yaw" axis="0 0 1"/>
        <geom pos="0 0 -0.02"/>
        <body name="right_hip_roll_link" pos="0 0 -0.05">
          <joint name="right_hip_roll" axis="1 0 0"/>
          <geom pos="0 0 -0.02"/>
          <body name="right_hip_pitch_link" pos="0 0 -0.05">
            <joint name="right_hip_pitch" axis="0 1 0"/>
            <geom pos="0 0 -0.02"/>
            <body name="right_knee_link" pos="0 0 -0.05">
              <joint name="right_knee" axis="0 1 0"/>
              <geom pos="0 0 -0.02"/>
              <body name="right_ankle_pitch_link" pos="0 0 -0.05">
                <joint name="right_ankle_pitch" axis="0 1 0"/>
                <geom pos="0 0 -0.02"/>
                <body name="right_ankle_roll_link" pos="0 0 -0.05">
                  <joint name="right_ankle_roll" axis="1 0 0"/>
                  <geom pos="0 0 -0.02"/>
                  <geom name="right_foot" type="box" size="0.04 0.02 0.005" pos="0 0 -0.04"/>
                  <site name="right_sole" pos="0 0 -0.045" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="torso" pos="0 0 0.05">
        <joint name="waist_yaw" axis="0 0 1"/>
        <geom type="box" size="0.04 0.08 0.1" pos="0 0 0.1"/>
        <body name="left_shoulder_pitch_link" pos="0 0.1 0">
          <joint name="left_shoulder_pitch" axis="0 1 0"/>
          <geom pos="0 0 -0.03"/>
          <body name="left_shoulder_roll_link" pos="0 0 -0.06">
            <joint name="left_shoulder_roll" axis="1 0 0"/>
            <geom pos="0 0 -0.03"/>
            <body name="left_shoulder_yaw_link" pos="0 0 -0.06">
              <joint name="left_shoulder_yaw" axis="0 0 1"/>
              <geom pos="0 0 -0.03"/>
              <body name="left_elbow_link" pos="0 0 -0.06">
                <joint name="left_elbow" axis="0 1 0"/>
                <geom pos="0 0 -0.03"/>
                <body name="left_wrist_roll_link" pos="0 0 -0.06">
                  <joint name="left_wrist_roll" axis="0 0 1"/>
                  <geom pos="0 0 -0.03"/>
                  <body name="left_gripper" pos="0 0 -0.07">
                    <geom type="box" size="0.02 0.03 0.01"/>
                    <body name="left_jaw_a" pos="0 0.015 -0.02">
                      <joint name="left_jaw_a" type="slide" axis="0 -1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
                    </body>
                    <body name="left_jaw_b" pos="0 -0.015 -0.02">
                      <joint name="left_jaw_b" type="slide" axis="0 1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="right_shoulder_pitch_link" pos="0 -0.1 0">
          <joint name="right_shoulder_pitch" axis="0 1 0"/>
          <geom pos="0 0 -0.03"/>
          <body name="right_shoulder_roll_link" pos="0 0 -0.06">
            <joint name="right_shoulder_roll" axis="1 0 0"/>
            <geom pos="0 0 -0.03"/>
            <body name="right_shoulder_yaw_link" pos="0 0 -0.06">
              <joint name="right_shoulder_yaw" axis="0 0 1"/>
              <geom pos="0 0 -0.03"/>
              <body name="right_elbow_link" pos="0 0 -0.06">
                <joint name="right_elbow" axis="0 1 0"/>
                <geom pos="0 0 -0.03"/>
                <body name="right_wrist_roll_link" pos="0 0 -0.06">
                  <joint name="right_wrist_roll" axis="0 0 1"/>
                  <geom pos="0 0 -0.03"/>
                  <body name="right_gripper" pos="0 0 -0.07">
                    <geom type="box" size="0.02 0.03 0.01"/>
                    <body name="right_jaw_a" pos="0 0.015 -0.02">
                      <joint name="right_jaw_a" type="slide" axis="0 -1 0" range="0 0.015"/>
                      <geom type="box" size="0.005 0.003 0.015"/>
                    </body>
                    <body name="right_jaw_b" pos="0 -0.015 -0.02">
                      <joint name="right_jaw_b" type="slide" axis="0 1 0" range="0 0.015"/>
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
  <actuator>
    <motor joint="left_hip_yaw"/>
    <motor joint="left_hip_roll"/>
    <motor joint="left_hip_pitch"/>
    <motor joint="left_knee"/>
    <motor joint="left_ankle_pitch"/>
    <motor joint="left_ankle_roll"/>
    <motor joint="right_hip_yaw"/>
    <motor joint="right_hip_roll"/>
    <motor joint="right_hip_pitch"/>
    <motor joint="right_knee"/>
    <motor joint="right_ankle_pitch"/>
    <motor joint="right_ankle_roll"/>
    <motor joint="waist_yaw"/>
    <motor joint="left_shoulder_pitch"/>
    <motor joint="left_shoulder_roll"/>
    <motor joint="left_shoulder_yaw"/>
    <motor joint="left_elbow"/>
    <motor joint="left_wrist_roll"/>
    <motor joint="left_jaw_a"/>
    <motor joint="left_jaw_b"/>
    <motor joint="right_shoulder_pitch"/>
    <motor joint="right_shoulder_roll"/>
    <motor joint="right_shoulder_yaw"/>
    <motor joint="right_elbow"/>
    <motor joint="right_wrist_roll"/>
    <motor joint="right_jaw_a"/>
    <motor joint="right_jaw_b"/>
  </actuator>
  <sensor>
    <touch site="left_sole"/>
    <touch site="right_sole"/>
  </sensor>
</mujoco>
