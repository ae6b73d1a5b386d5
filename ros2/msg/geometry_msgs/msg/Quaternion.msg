# An orientation as a unit quaternion (default: none, w = 1).
float64 x 0
float64 y 0
float64 z 0
float64 w 1
