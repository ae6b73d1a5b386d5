# The geometry of an occupancy grid.
# When the map was made.
builtin_interfaces/Time map_load_time
# Cell size (metres per cell).
float32 resolution
# Cells along x, cells along y.
uint32 width
uint32 height
# Where the corner of cell (0, 0) lies in the frame of the header (the corner at the
# lowest x and y of that cell).
geometry_msgs/Pose origin
