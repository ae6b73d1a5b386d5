# How a flat data array is indexed: dimensions outermost first, and the elements before the
# first one.
MultiArrayDimension[] dim
uint32 data_offset
