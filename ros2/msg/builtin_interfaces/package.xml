<?xml version="1.0"?>
<!-- Only what rosidl needs to translate this package's messages into IDL (ros2/CMakeLists.txt):
     flockmap's copy of the ROS 2 package's interface, for the types that
     flockmap-monitor --ros2 publishes. Field names and types are those of ROS 2 Humble's
     builtin_interfaces (ros2/README.md). -->
<package format="3">
  <name>builtin_interfaces</name>
  <version>0.0.0</version>
  <description>ROS 2 builtin_interfaces/Time, as flockmap publishes it</description>
  <maintainer email="flockmap@localhost">flockmap</maintainer>
  <license>Apache-2.0</license>
</package>
