# The design study's rate (docs/design.md, "Rate"): 10,000 Latin-hypercube designs of
# stiffness_opt.yaml's variables, both goals' exact optima and misses, and 4 robustness draws a
# design at σ 0.10 (the per-episode oracle: five exact solves a goal):
#   build/knuckle design models/studies/bench_10k_draws.yaml --out /tmp/bench_10k_draws --no-plot
# prints the designs a second on stderr at the end.
base: ../pinch.yaml
goals:
  - {name: pinch, angles_deg: [85, 25, 20]}
  - {name: wrap, angles_deg: [60, 40, 25]}
# Judged 0.25° inside the 1° tolerance: an optimiser finds designs whose optimum ends with a joint
# on the tolerance's edge, where MuJoCo's settled angles (within about 0.1° of Eq. 1's) decide
# whether one step more is needed; the MuJoCo confirmation runs at the full tolerance.
margin_deg: 0.25
variables:
  - {key: finger.neutral_deg, knuckle: 1, values: [40]}
  - {key: finger.k0_nmm_per_rad, knuckle: 1, range: [70, 130]}
  - {key: finger.k0_nmm_per_rad, knuckle: 2, range: [70, 130]}
  - {key: finger.k0_nmm_per_rad, knuckle: 3, range: [70, 130]}
  - {key: finger.alpha_per_psi, knuckle: 1, range: [0.15, 0.45]}
  - {key: finger.alpha_per_psi, knuckle: 2, range: [0.15, 0.45]}
  - {key: finger.alpha_per_psi, knuckle: 3, range: [0.15, 0.45]}
  - {key: finger.moment_arm_mm, knuckle: 1, range: [0.8, 1.2]}
  - {key: finger.moment_arm_mm, knuckle: 2, range: [0.8, 1.2]}
  - {key: finger.moment_arm_mm, knuckle: 3, range: [0.8, 1.2]}
search:
  method: lhs
  samples: 10000
  seed: 1
robustness:
  sigma: 0.10
  draws: 4
