# knuckle calibrate --from-plant models/pinch.yaml
finger:
  k0_nmm_per_rad: [120.3, 119.4, 118.9]
  alpha_per_psi: [0.267, 0.2691, 0.2702]
  stiffness_maps:        # one entry per knuckle: linear (the lists above) or its table
    - {p_psi: [0, 1, 2, 3, 4, 5], k_nmm_per_rad: [118.9, 154.1, 186.8, 217.3, 247.8, 278.1], sigma: [0.0669, 0.0673, 0.0627, 0.0558, 0.0503, 0.0458], interp: monotone}
    - {p_psi: [0, 1, 2, 3, 4, 5], k_nmm_per_rad: [117.9, 153.1, 185.8, 216.4, 246.8, 277.2], sigma: [0.0676, 0.0678, 0.0631, 0.0561, 0.0505, 0.0459], interp: monotone}
    - {p_psi: [0, 1, 2, 3, 4, 5], k_nmm_per_rad: [117.5, 152.7, 185.3, 215.9, 246.3, 276.7], sigma: [0.0681, 0.0682, 0.0634, 0.0563, 0.0506, 0.046], interp: monotone}
