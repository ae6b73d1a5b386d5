# A grid map with several layers of float32 cells.
std_msgs/Header header
GridMapInfo info
# Names of the layers, one per element of data.
string[] layers
# The layers a cell must have a value in to be valid.
string[] basic_layers
# Each layer's cells (its layout names the storage order).
std_msgs/Float32MultiArray[] data
# Index of the first row and column of the circular buffer.
uint16 outer_start_index
uint16 inner_start_index
