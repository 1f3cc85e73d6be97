<!-- Workpiece sorting (paper Sec. V-A, easy): one arm sorts three coloured workpieces into
     the containers of matching colour. Arm mount: site mount_arm. -->
<mujoco model="workpiece_sorting">
  <include file="cell_common.xml"/>
  <default>
    <default class="container_wall">
      <geom type="box" condim="3" friction="1 0.01 0.001"/>
    </default>
  </default>
  <worldbody>
    <site name="mount_arm" pos="0 -0.36 0.75" euler="0 0 0"/>
    <!-- Workpieces: 5 cm cubes, 0.1 kg, nominal positions (jittered per seed by cosim/task/initial_state.py). -->
    <body name="red_workpiece" pos="-0.16 0.0 0.775">
      <freejoint/>
      <geom class="object" type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.85 0.12 0.1 1"/>
    </body>
    <body name="green_workpiece" pos="0.0 0.0 0.775">
      <freejoint/>
      <geom class="object" type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.1 0.7 0.2 1"/>
    </body>
    <body name="blue_workpiece" pos="0.16 0.0 0.775">
      <freejoint/>
      <geom class="object" type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.15 0.3 0.9 1"/>
    </body>
    <!-- Containers: open boxes, inner 0.13 m x 0.13 m, walls 5 cm high. -->
    <body name="red_container" pos="-0.24 0.24 0.75">
      <geom class="container_wall" size="0.073 0.073 0.004" pos="0 0 0.004" rgba="0.7 0.15 0.12 1"/>
      <geom class="container_wall" size="0.004 0.073 0.025" pos="0.069 0 0.033" rgba="0.7 0.15 0.12 1"/>
      <geom class="container_wall" size="0.004 0.073 0.025" pos="-0.069 0 0.033" rgba="0.7 0.15 0.12 1"/>
      <geom class="container_wall" size="0.065 0.004 0.025" pos="0 0.069 0.033" rgba="0.7 0.15 0.12 1"/>
      <geom class="container_wall" size="0.065 0.004 0.025" pos="0 -0.069 0.033" rgba="0.7 0.15 0.12 1"/>
    </body>
    <body name="green_container" pos="0.0 0.27 0.75">
      <geom class="container_wall" size="0.073 0.073 0.004" pos="0 0 0.004" rgba="0.15 0.6 0.2 1"/>
      <geom class="container_wall" size="0.004 0.073 0.025" pos="0.069 0 0.033" rgba="0.15 0.6 0.2 1"/>
      <geom class="container_wall" size="0.004 0.073 0.025" pos="-0.069 0 0.033" rgba="0.15 0.6 0.2 1"/>
      <geom class="container_wall" size="0.065 0.004 0.025" pos="0 0.069 0.033" rgba="0.15 0.6 0.2 1"/>
      <geom class="container_wall" size="0.065 0.004 0.025" pos="0 -0.069 0.033" rgba="0.15 0.6 0.2 1"/>
    </body>
    <body name="blue_container" pos="0.24 0.24 0.75">
      <geom class="container_wall" size="0.073 0.073 0.004" pos="0 0 0.004" rgba="0.15 0.3 0.75 1"/>
      <geom class="container_wall" size="0.004 0.073 0.025" pos="0.069 0 0.033" rgba="0.15 0.3 0.75 1"/>
      <geom class="container_wall" size="0.004 0.073 0.025" pos="-0.069 0 0.033" rgba="0.15 0.3 0.75 1"/>
      <geom class="container_wall" size="0.065 0.004 0.025" pos="0 0.069 0.033" rgba="0.15 0.3 0.75 1"/>
      <geom class="container_wall" size="0.065 0.004 0.025" pos="0 -0.069 0.033" rgba="0.15 0.3 0.75 1"/>
    </body>
  </worldbody>
</mujoco>
