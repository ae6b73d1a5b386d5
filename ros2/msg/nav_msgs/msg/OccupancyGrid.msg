# A 2-D grid map. data: row-major, cell (0, 0) first; each 0 .. 100 or -1 (unknown).
# flockmap: the scaled estimate, see ros2/README.md.
std_msgs/Header header
MapMetaData info
int8[] data
