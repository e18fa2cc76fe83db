# Which knuckle stiffness serves the pinch and the wrap together (docs/design.md): K0 and α of each
# knuckle and the proximal moment arm of the paper's finger, a Latin hypercube of 200 designs, the
# proximal neutral angle held at 40° (where Fig. 7 finds both grasps reachable).
base: ../pinch.yaml
goals:
  - {name: pinch, angles_deg: [85, 25, 20]}
  - {name: wrap, angles_deg: [60, 40, 25]}
variables:
  - {key: finger.neutral_deg, knuckle: 1, values: [40]}
  - {key: finger.k0_nmm_per_rad, knuckle: 1, range: [70, 130]}
  - {key: finger.k0_nmm_per_rad, knuckle: 2, range: [70, 130]}
  - {key: finger.k0_nmm_per_rad, knuckle: 3, range: [70, 130]}
  - {key: finger.alpha_per_psi, knuckle: 1, range: [0.15, 0.45]}
  - {key: finger.alpha_per_psi, knuckle: 2, range: [0.15, 0.45]}
  - {key: finger.alpha_per_psi, knuckle: 3, range: [0.15, 0.45]}
  - {key: finger.moment_arm_mm, knuckle: 1, range: [0.8, 1.2]}
search:
  method: lhs
  samples: 200
  seed: 1
robustness:
  sigma: 0.10
  draws: 4
