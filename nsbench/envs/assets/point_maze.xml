<!-- nsbench's deceptive maze: a point mass (two slide joints, a motor on each) starts inside a
     U-shaped cup whose closed side faces the goal. Heading straight for the goal ends against
     the cup's wall 3 m short of it; reaching it means first moving away (2.5 m south, out of the
     cup, round a side wall). Walls have friction: what hits one stops. Arena 10 m x 11 m. Units: metres, seconds, kilograms. -->
<mujoco model="nsbench_point_maze">
  <compiler angle="radian"/>
  <option timestep="0.01" integrator="implicitfast"/>
  <default>
    <geom contype="1" conaffinity="1" friction="1 0.005 0.0001" rgba="0.55 0.55 0.6 1"/>
    <default class="wall">
      <geom type="box" rgba="0.45 0.47 0.55 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="6 6.5 0.1" pos="0 1.5 0" rgba="0.85 0.88 0.85 1" contype="0" conaffinity="0"/>
    <!-- the arena -->
    <geom name="wall_south" class="wall" pos="0 -4.1 0.25" size="5.2 0.1 0.25"/>
    <geom name="wall_north" class="wall" pos="0 7.1 0.25" size="5.2 0.1 0.25"/>
    <geom name="wall_west" class="wall" pos="-5.1 1.5 0.25" size="0.1 5.5 0.25"/>
    <geom name="wall_east" class="wall" pos="5.1 1.5 0.25" size="0.1 5.5 0.25"/>
    <!-- the cup: closed towards the goal (north), open to the south -->
    <geom name="cup_north" class="wall" pos="0 2.1 0.25" size="2.2 0.1 0.25"/>
    <geom name="cup_west" class="wall" pos="-2.1 -0.2 0.25" size="0.1 2.2 0.25"/>
    <geom name="cup_east" class="wall" pos="2.1 -0.2 0.25" size="0.1 2.2 0.25"/>
    <!-- the goal: a marker only, it touches nothing -->
    <geom name="goal" type="cylinder" pos="0 5 0.01" size="0.5 0.01" rgba="0.2 0.75 0.3 0.6" contype="0" conaffinity="0"/>
    <body name="agent" pos="0 0 0.2">
      <joint name="x" type="slide" axis="1 0 0" damping="1"/>
      <joint name="y" type="slide" axis="0 1 0" damping="1"/>
      <geom name="agent" type="sphere" size="0.2" mass="1" rgba="0.85 0.35 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="fx" joint="x" gear="2" ctrlrange="-1 1" ctrllimited="true"/>
    <motor name="fy" joint="y" gear="2" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
