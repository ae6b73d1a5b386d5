name: small
seed: 7
field:
  gaussians:
    - {theta: 1, mean: [0, 0], cov: [[1, 0], [0, 1]]}
grid: {x: [-1, 1], y: [-1, 1], spacing: 0.5}
agents:
  count: 3
  capacity: 5
  informed: 1
  positions: [[0, 0], [0.5, 0], [0, 0.5]]
  sensing_range: [1.0, 1.2, 0.8]
  comm_range: 1.2
  sense_every: 2
  estimate_every: 4
sensing: {c_v: 0.5}
consensus: {weights: wd1, f_w1: 0.5, f_w2: 0.5, iterations: 3}
temporal: average
flocking: {epsilon: 0.1, h: 0.2, a: 1, b: 2, k_c: 1.2, c1_alpha: 1, c2_alpha: 2, c1_t: 1, c2_t: 2, k1: 0.95, k2: 1, k3: 0.5, k4: 0.5, k_dam: 0.5}
leader: {speed: 0.4, hold_steps: 0}
time: {dt: 0.02, steps: 50}
