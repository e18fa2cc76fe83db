# A finger of four knuckles (a user's own design, docs/fingers.md), its distal knuckle with a
# measured stiffness table instead of K0 (1 + α P); a curl it reaches. The plant's MJCF is written
# from the finger section.
finger:
  knuckles: 4
  neutral_deg: [40, 0, 0, 0]     # θ0, proximal, middle1, middle2, distal
  k0_nmm_per_rad: [100, 100, 100, 80]  # the distal knuckle's is its table's K at 0 psi
  alpha_per_psi: 0.3             # one number: every knuckle (the distal one's is its table's)
  stiffness_maps:                # per knuckle: linear, or a bench table (interpolated, constant beyond)
    - linear
    - linear
    - linear
    - {p_psi: [0, 1, 2, 3, 4, 5], k_nmm_per_rad: [80, 95, 115, 140, 170, 205], sigma: 0.05, interp: monotone}
  moment_arm_mm: [1, 1, 1, 1]
  link_length_mm: [45, 35, 28, 20]
  link_radius_mm: [8, 7, 6, 5]
  range_min_deg: -20
  range_max_deg: [120, 115, 110, 100]
  pressure_max_psi: 5
  tension_max_n: 150
  sigma: 0.0
goal:
  name: curl
  angles_deg: [75, 30, 25, 20]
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
