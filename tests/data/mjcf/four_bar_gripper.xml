<!-- A parallel gripper of two four-bar linkages (as the Robotiq 2F-85): on each side a driver
     link with a coupler and a follower, and a spring link whose end a connect equality ties
     to the follower, closing the loop. One motor drives the right driver; a joint equality
     mirrors the left driver. Hinges about x: the fingers move in the y-z plane. -->
<mujoco model="four bar gripper">
  <default>
    <joint axis="1 0 0" range="-0.8 0.8"/>
    <geom type="capsule" size="0.004 0.01"/>
  </default>
  <worldbody>
    <body name="base">
      <geom type="box" size="0.02 0.04 0.01"/>
      <body name="right_driver" pos="0 0.01 0.01">
        <joint name="right_driver_joint"/>
        <geom pos="0 0.01 0.01"/>
        <body name="right_coupler" pos="0 0.02 0.02">
          <joint name="right_coupler_joint"/>
          <geom pos="0 0 0.01"/>
          <body name="right_follower" pos="0 0 0.03">
            <joint name="right_follower_joint"/>
            <geom type="sphere" size="0.006" pos="0 -0.005 0.01"/>
          </body>
        </body>
      </body>
      <body name="right_spring_link" pos="0 0.02 0.01">
        <joint name="right_spring_link_joint"/>
        <geom pos="0 0.01 0.015"/>
      </body>
      <body name="left_driver" pos="0 -0.01 0.01">
        <joint name="left_driver_joint"/>
        <geom pos="0 -0.01 0.01"/>
        <body name="left_coupler" pos="0 -0.02 0.02">
          <joint name="left_coupler_joint"/>
          <geom pos="0 0 0.01"/>
          <body name="left_follower" pos="0 0 0.03">
            <joint name="left_follower_joint"/>
            <geom type="sphere" size="0.006" pos="0 0.005 0.01"/>
          </body>
        </body>
      </body>
      <body name="left_spring_link" pos="0 -0.02 0.01">
        <joint name="left_spring_link_joint"/>
        <geom pos="0 -0.01 0.015"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect body1="right_follower" body2="right_spring_link" anchor="0 0 0.01"/>
    <connect body1="left_follower" body2="left_spring_link" anchor="0 0 0.01"/>
    <joint joint1="left_driver_joint" joint2="right_driver_joint" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <position name="fingers" joint="right_driver_joint" kp="10"/>
  </actuator>
</mujoco>
