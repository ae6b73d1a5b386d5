# When and in which coordinate frame the data of a message holds.
builtin_interfaces/Time stamp
# flockmap: "map" (the scenario's plane, metres).
string frame_id
