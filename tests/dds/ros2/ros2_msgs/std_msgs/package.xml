<?xml version="1.0"?>
<!-- Only what the tests need of ROS 2's std_msgs: its name (the message files are the upstream ones'
     definitions, ROS 2 Humble .. Jazzy; see ../README.md). -->
<package format="3">
  <name>std_msgs</name>
</package>
