# A multi-array of 32-bit floats.
MultiArrayLayout layout
float32[] data
