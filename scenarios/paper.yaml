# flockmap scenario: the mapping run of La and Sheng (IEEE Trans. Cybernetics, 2013), Section V.
# Every key is required (a missing or unknown key is an error); the comments say where each
# value comes from. "paper" = the paper gives it; "chosen" = the paper does not, and flockmap
# picks it for the reason given (ALGORITHMS.md section 8 lists what the paper leaves out).
name: paper
description: "7 agents, 2 informed, sweep the paper's four-Gaussian field (Fig. 3-12)"
seed: 1                       # chosen: any; every random stream derives from it

field:
  # F = sum theta_j N(mu_j, C_j): paper, (1)-(2) and Section V. Alternatively
  # `file: truth.csv` (columns x,y,value on a regular lattice, relative to this file).
  gaussians:
    - {theta: 20, mean: [2.0, 2.0], cov: [[2.25, 0.2999], [0.2999, 2.25]]}
    - {theta: 50, mean: [1.0, 0.5], cov: [[1.25, 0.1666], [0.1666, 1.25]]}
    - {theta: 35, mean: [4.3, 3.5], cov: [[1.25, 0.1666], [0.1666, 1.25]]}
    - {theta: 40, mean: [3.0, -3.0], cov: [[1.25, 0.1666], [0.1666, 1.25]]}

grid:
  # paper (its figures): x = -5.5:0.5:5.5, y = -5:0.5:5, 23 x 21 = 483 cells
  x: [-5.5, 5.5]
  y: [-5.0, 5.0]
  spacing: 0.5

agents:
  count: 7                    # paper
  informed: 2                 # paper: the 2 agents closest to the target at start
  # chosen: below the field's first lane, as in the paper's Fig. 3; positions are drawn
  # with the seed until the communication graph is connected. Alternatively
  # `positions: [[x, y], ...]` with one entry per agent.
  start_region: {x: [-5.0, -3.0], y: [-7.5, -6.0]}
  sensing_range: 1.6          # chosen: the paper's consensus experiment (Section V-A) uses r_s = 1.6
  comm_range: 1.2             # chosen: r = k_c d with d = 1, so 7 agents form a hexagon 2 wide
  sense_every: 10             # chosen: steps between measurements; the flock moves about
                              # 0.08 (a sixth of a cell) in 10 steps, so nothing is missed
  estimate_every: 10          # chosen: each agent publishes its fused map after every sensing step
  max_speed: 1.8              # chosen (the default, 4 x leader.speed): no agent goes faster (its
                              # velocity is clamped, each clamp counted); the flock peaks at 0.70
                              # (step 28), so this run never reaches it. Who can be whose
                              # neighbour next step rests on it (docs/LOCALITY.md)

sensing:
  c_v: 0.01                   # paper (Section V-A); must be in (0, 1)

consensus:
  weights: ratio              # flockmap's exact weighted average; wd1, wd2 = the paper's designs
  f_w1: 0.9                   # chosen: c_w1 at 90% of its bound (19), as the paper asks c_w1 < bound
  f_w2: 0.9                   # chosen: c_w2 at 90% of its bound (24)
  iterations: 20              # chosen: L per sensing step; with 20 the distributed map is within
                              # 0.1% of the centralised one (10 leave up to 4%)

temporal: weighted            # (27)-(29) with the off-by-one fixed; or `average`

flocking:
  # Olfati-Saber (2006) Section VIII defaults for epsilon, a, b and k_c:
  epsilon: 0.1
  h: 0.7                      # chosen, not OS's 0.2: at d = 1 the sigma-norm puts the
                              # whole attraction well (d to r) in the bump's tail, where h = 0.2
                              # leaves it too shallow to hold the flock together (it fragments)
  a: 5.0
  b: 5.0
  k_c: 1.2                    # d = comm_range / k_c = 1.0
  # chosen, tuned to the paper's Fig. 4 (informed centre of mass about 0.3 behind the target):
  c1_alpha: 5.0               # stiff enough that 2 informed agents drag 5 others round the turns
  c2_alpha: 4.47213595499958  # 2 sqrt(c1_alpha), critical damping of relative motion
  c1_t: 1.0
  c2_t: 2.0                   # 2 sqrt(c1_t)
  k1: 0.95                    # Algorithm 2 switch, in (0.9, 1)
  k2: 1.0
  k3: 0.5
  k4: 0.5                     # Algorithm 3: damp within K4 r of the target, in (0, 1)
  k_dam: 0.5

leader:
  speed: 0.45                 # chosen: with dt below, the sweep takes 4449 steps (the paper: about 4400)
  hold_steps: 300             # chosen: the target waits at the start while the flock forms

time:
  dt: 0.02                    # Olfati-Saber suggests 0.01-0.03
  steps: until_path_end       # or a number of steps
