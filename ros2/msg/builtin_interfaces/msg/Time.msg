# A point in time: sec seconds plus nanosec nanoseconds (0 .. 999999999) after the epoch of the
# clock that made it. flockmap: the run's time, step * dt (ros2/README.md).
int32 sec
uint32 nanosec
