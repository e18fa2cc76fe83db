# A finger of two knuckles (a user's own design, docs/fingers.md): longer links, a stiffer proximal
# knuckle, a goal it reaches. The plant's MJCF is written from the finger section.
finger:
  knuckles: 2
  neutral_deg: [40, 0]           # θ0, proximal, distal
  k0_nmm_per_rad: [120, 100]     # unpressurised stiffness K0 per knuckle
  alpha_per_psi: [0.3, 0.3]      # K = K0 (1 + α P)
  moment_arm_mm: [1.2, 1]        # r_j of Eq. 1
  link_length_mm: [60, 40]
  link_radius_mm: [9, 7]
  range_min_deg: -20
  range_max_deg: [120, 110]
  pressure_max_psi: 5
  tension_max_n: 150
  sigma: 0.0
goal:
  name: hook
  angles_deg: [80, 30]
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
