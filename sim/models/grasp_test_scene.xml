<!-- Scene for the grasp physics test: floor, light, one table, a cube and a cylinder. -->
<mujoco model="grasp_test_scene">
  <include file="physics_options.xml"/>
  <include file="youbot.xml"/>

  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.5 0.5 0.5"/>
  </visual>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" group="0" rgba="0.8 0.8 0.75 1"/>
    <!-- Round table: 0.80 m diameter, 0.185 m high, centre at the origin. -->
    <geom name="table" type="cylinder" size="0.4 0.0925" pos="0 0 0.0925" group="2"
          rgba="0.55 0.35 0.2 1"/>

    <body name="cube" pos="-0.32 0.08 0.21">
      <freejoint name="cube"/>
      <geom name="cube" type="box" size="0.025 0.025 0.025" mass="0.12" group="3"
            rgba="0.8 0.15 0.15 1"/>
    </body>
    <body name="cylinder" pos="-0.32 -0.08 0.235">
      <freejoint name="cylinder"/>
      <geom name="cylinder" type="cylinder" size="0.025 0.05" mass="0.2" group="3"
            rgba="0.15 0.35 0.85 1"/>
    </body>
  </worldbody>
</mujoco>
