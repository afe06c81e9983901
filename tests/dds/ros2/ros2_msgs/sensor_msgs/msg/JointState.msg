# sensor_msgs/msg/JointState (ROS 2 common_interfaces, sensor_msgs/msg/JointState.msg): the state of
# a set of joints. Each joint is named; position, velocity and effort are either empty or as long
# as name.

std_msgs/Header header

string[] name
float64[] position
float64[] velocity
float64[] effort
