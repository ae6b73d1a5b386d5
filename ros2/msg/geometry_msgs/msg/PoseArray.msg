# Poses in the frame of the header. flockmap: one per agent, in agent id order.
std_msgs/Header header
Pose[] poses
