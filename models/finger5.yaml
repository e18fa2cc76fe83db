# A finger of five knuckles (docs/fingers.md): its control lattice (21^5 × 151 = 6.2e8 states) is
# beyond Dijkstra's arrays, so its exact optimum is A*'s (`knuckle optimal` says which searched).
# The plant's MJCF is written from the finger section.
finger:
  knuckles: 5
  neutral_deg: [40, 0, 0, 0, 0]
  k0_nmm_per_rad: 100
  alpha_per_psi: 0.3
  moment_arm_mm: 1
  link_length_mm: [40, 32, 26, 20, 16]
  link_radius_mm: [8, 7, 6, 5.5, 5]
  range_min_deg: -20
  range_max_deg: [120, 115, 110, 105, 100]
  pressure_max_psi: 5
  tension_max_n: 150
  sigma: 0.0
goal:
  name: curl
  angles_deg: [75, 30, 25, 20, 15]
  tolerance_deg: 1.0
problem:
  pressure_step_psi: 0.25
  tension_step_n: 1.0
  cost: positive_work
  gamma: 20
planner:
  iterations: 150
  time_per_step_s: 0
  step_cap: 600
  cutoff_s: 100
  seed: 1
plant:
  model: generated
  gravity: true
  medium: water
