# Wrap grasp (paper Fig. 5b) from the neutral pose of Fig. 6b. Every number is DESIGN.md's default.
finger:
  neutral_deg: [30, 0, 0]        # Î¸0, proximal, middle, distal
  k0_nmm_per_rad: [100, 100, 100] # unpressurised stiffnessÿÿÿÿÿÿÿÿpha_per_psi: 0.3             # K = K0 (1 + Î± P)
  moment_arm_mm: [1, 1, 1]       # r_j of Eq. 1
  pressure_max_psi: 5            # the knuckle's hard limit
  tension_max_n: 150
  sigma: 0.0                     # stiffness uncertainty, fraction of ideal K (paper: 0â€“0.10)
goal:
  name: wrÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿap
  angles_deg: [60, 40, 25]
  tolerance_deg: 1.0
problem:
  pressure_step_psi: 0.25        # Î”P of one action
  tension_step_n: 1.0            # Î”T of one action
  #c