<!-- A two-finger hand on a Cartesian mount (three slides above the palm, as an arm): an index
     finger whose three flexion hinges about x one tendon drives (1 DOF in the y-z plane) and a
     thumb of three hinges about different axes (3 DOF), both with touch sensors at their tips
     (as the Tetheria Aero hand). -->
<mujoco model="one dof finger thumb">
  <default>
    <geom type="capsule" size="0.006 0.012"/>
    <joint range="-1.5 1.5"/>
  </default>
  <worldbody>
    <body name="mount_x">
      <joint name="mount_x" type="slide" axis="1 0 0" range="-1 1"/>
      <geom type="sphere" size="0.01"/>
      <body name="mount_y">
        <joint name="mount_y" type="slide" axis="0 1 0" range="-1 1"/>
        <geom type="sphere" size="0.01"/>
        <body name="mount_z">
          <joint name="mount_z" type="slide" axis="0 0 1" range="-1 1"/>
          <geom type="sphere" size="0.01"/>
          <body name="hand_base" pos="0 0 -0.05">
            <geom type="box" size="0.04 0.04 0.01"/>
            <body name="index_proximal" pos="0.02 0 -0.02">
              <joint name="index_mcp" axis="1 0 0"/>
              <geom pos="0 0 -0.015"/>
              <body name="index_middle" pos="0 0 -0.03">
                <joint name="index_pip" axis="1 0 0"/>
                <geom pos="0 0 -0.015"/>
                <body name="index_distal" pos="0 0 -0.03">
                  <joint name="index_dip" axis="1 0 0"/>
                  <geom type="sphere" size="0.007" pos="0 0 -0.01"/>
                  <site name="index_tip" pos="0 0 -0.012" size="0.008"/>
                </body>
              </body>
            </body>
            <body name="thumb_base" pos="-0.03 0.02 -0.01">
              <joint name="thumb_rotation" axis="0 0 1"/>
              <geom pos="0 0 -0.01"/>
              <body name="thumb_proximal" pos="0 0 -0.02">
                <joint name="thumb_mcp" axis="0 1 0"/>
                <geom pos="0 0 -0.015"/>
                <body name="thumb_distal" pos="0 0 -0.03">
                  <joint name="thumb_ip" axis="1 0 0"/>
                  <geom type="sphere" size="0.007" pos="0 0 -0.01"/>
                  <site name="thumb_tip" pos="0 0 -0.012" size="0.008"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="index_curl">
      <joint joint="index_mcp" coef="1"/>
      <joint joint="index_pip" coef="1"/>
      <joint joint="index_dip" coef="1"/>
    </fixed>
  </tendon>
  <actuator>
    <position joint="mount_x" kp="500"/>
    <position joint="mount_y" kp="500"/>
    <position joint="mount_z" kp="500"/>
    <position name="index" tendon="index_curl" kp="5"/>
    <position name="thumb_rotation" joint="thumb_rotation" kp="5"/>
    <position name="thumb_mcp" joint="thumb_mcp" kp="5"/>
    <position name="thumb_ip" joint="thumb_ip" kp="5"/>
  </actuator>
  <sensor>
    <touch site="index_tip"/>
    <touch site="thumb_tip"/>
  </sensor>
</mujoco>
