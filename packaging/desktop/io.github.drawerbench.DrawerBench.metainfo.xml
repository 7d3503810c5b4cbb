<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.drawerbench.DrawerBench</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>LicenseRef-proprietary</project_license>
  <name>DrawerBench</name>
  <summary>Teach a UR5 to open a drawer from one demonstration</summary>
  <description>
    <p>
      DrawerBench records a person opening a drawer with an RGB-D wrist camera, detects the
      drawer or door front, plans the grasp from the hand-eye calibration and the TCP-to-gripper
      transform, and drives a Universal Robots UR5 with a Robotiq gripper through approach,
      grasp, opening and closing under hybrid force/position control, with a live force plot.
    </p>
    <p>Features:</p>
    <ul>
      <li>A 3D point-cloud view of the demonstration with every detection hypothesis</li>
      <li>Hand-eye calibration with automatic viewpoints around a ChArUco board</li>
      <li>Feasibility checks (inverse kinematics, joint limits, collisions) before any motion</li>
      <li>Step-through execution with a force watchdog and an always-visible stop</li>
      <li>A built-in simulated cell that speaks the robot's real protocols on loopback</li>
      <li>Force logs, trial reports and campaign tables for reports</li>
    </ul>
  </description>
  <launchable type="desktop-id">drawerbench.desktop</launchable>
  <url type="homepage">https://github.com/drawerbench/drawerbench</url>
  <developer_name>The DrawerBench engineers</developer_name>
  <categories>
    <category>Science</category>
    <category>Robotics</category>
  </categories>
  <provides>
    <binary>drawerbench</binary>
    <binary>drawerctl</binary>
  </provides>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-16">
      <description>
        <p>The first release: detection, calibration, planning, execution, the workbench GUI and the simulated cell.</p>
      </description>
    </release>
  </releases>
</component>
