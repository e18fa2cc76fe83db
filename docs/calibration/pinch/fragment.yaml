# knuckle calibrate --from-plant models/pinch.yaml
finger:
  k0_nmm_per_rad: [101.3, 100.5, 100.1]
  alpha_per_psi: [0.2963, 0.2985, 0.2998]
