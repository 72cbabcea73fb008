<!-- A five-finger hand whose thumb is named "t": four fingers in a row along x at the front
     of the palm, flexing about x; the thumb on the side of the palm, turning about z, then
     flexing. Found as the thumb by its opposition, not its name. -->
<mujoco model="five fingers">
  <default>
    <geom type="capsule" size="0.006 0.012"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.045 0.03 0.01"/>
      <body name="i_proximal" pos="0.03 0.03 0">
        <joint name="i_abd" axis="0 0 1"/>
        <joint name="i_mcp" axis="1 0 0"/>
        <geom pos="0 0.015 0" euler="90 0 0"/>
        <body name="i_distal" pos="0 0.03 0">
          <joint name="i_pip" axis="1 0 0"/>
          <geom type="sphere" size="0.007" pos="0 0.01 0"/>
        </body>
      </body>
      <body name="m_proximal" pos="0.01 0.03 0">
        <joint name="m_abd" axis="0 0 1"/>
        <joint name="m_mcp" axis="1 0 0"/>
        <geom pos="0 0.015 0" euler="90 0 0"/>
        <body name="m_distal" pos="0 0.03 0">
          <joint name="m_pip" axis="1 0 0"/>
          <geom type="sphere" size="0.007" pos="0 0.01 0"/>
        </body>
      </body>
      <body name="r_proximal" pos="-0.01 0.03 0">
        <joint name="r_abd" axis="0 0 1"/>
        <joint name="r_mcp" axis="1 0 0"/>
        <geom pos="0 0.015 0" euler="90 0 0"/>
        <body name="r_distal" pos="0 0.03 0">
          <joint name="r_pip" axis="1 0 0"/>
          <geom type="sphere" size="0.007" pos="0 0.01 0"/>
        </body>
      </body>
      <body name="l_proximal" pos="-0.03 0.03 0">
        <joint name="l_abd" axis="0 0 1"/>
        <joint name="l_mcp" axis="1 0 0"/>
        <geom pos="0 0.015 0" euler="90 0 0"/>
        <body name="l_distal" pos="0 0.03 0">
          <joint name="l_pip" axis="1 0 0"/>
          <geom type="sphere" size="0.007" pos="0 0.01 0"/>
        </body>
      </body>
      <body name="t_base" pos="0.05 -0.02 0" euler="0 0 -60">
        <joint name="t_rot" axis="0 1 0"/>
        <joint name="t_mcp" axis="0 0 1"/>
        <geom pos="0.015 0 0" euler="0 90 0"/>
        <body name="t_distal" pos="0.03 0 0">
          <joint name="t_ip" axis="0 0 1"/>
          <geom type="sphere" size="0.007" pos="0.01 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="i_abd" kp="5"/>
    <position joint="i_mcp" kp="5"/>
    <position joint="i_pip" kp="5"/>
    <position joint="m_abd" kp="5"/>
    <position joint="m_mcp" kp="5"/>
    <position joint="m_pip" kp="5"/>
    <position joint="r_abd" kp="5"/>
    <position joint="r_mcp" kp="5"/>
    <position joint="r_pip" kp="5"/>
    <position joint="l_abd" kp="5"/>
    <position joint="l_mcp" kp="5"/>
    <position joint="l_pip" kp="5"/>
    <position joint="t_rot" kp="5"/>
    <position joint="t_mcp" kp="5"/>
    <position joint="t_ip" kp="5"/>
  </actuator>
</mujoco>
