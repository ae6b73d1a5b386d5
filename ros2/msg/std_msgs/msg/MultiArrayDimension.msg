# One dimension of a multi-array: its name, its number of elements, and the stride (elements of
# this dimension and all the ones after it).
string label
uint32 size
uint32 stride
