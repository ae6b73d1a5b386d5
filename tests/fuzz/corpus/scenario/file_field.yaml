name: "from a file"
description: ~
seed: 18446744073709551615
field: {file: "field.csv"}
grid: {x: [0, 4], y: [0, 2], spacing: 1}
agents:
  count: 2
  informed: 2
  start_region: {x: [0, 1], y: [0, 1]}
  sensing_range: 2
  comm_range: 3
  sense_every: 1
  estimate_every: 1
  max_speed: 2.5
sensing: {c_v: 0.01}
consensus: {weights: wd2, f_w1: 0.9, f_w2: 0.9, iterations: 1}
temporal: weighted
flocking: {epsilon: 0.1, h: 0.7, a: 5, b: 5, k_c: 1.2, c1_alpha: 5, c2_alpha: 4.47, c1_t: 1, c2_t: 2, k1: 0.95, k2: 1, k3: 0.5, k4: 0.5, k_dam: 0.5}
leader: {speed: 1e-1, hold_steps: 10}
time: {dt: 0.05, steps: until_path_end}
