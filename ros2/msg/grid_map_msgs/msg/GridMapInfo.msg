# The geometry of a grid map.
# Cell size (metres).
float64 resolution
# Extent along x and along y (metres).
float64 length_x
float64 length_y
# Pose of the centre of the map in the frame of the header.
geometry_msgs/Pose pose
