# Which knuckles serve the pinch and the wrap together for the least energy (docs/design.md): K0, α
# and the moment arm of each knuckle of the paper's finger, searched by NLopt (ISRES over the box,
# then COBYLA from its best), the proximal neutral angle held at 40° (where Fig. 7 finds both grasps
# reachable). Compared in docs/design.md with stiffness_lhs1000.yaml, a Latin hypercube of 1,000
# designs of the same variables; the best designs are run closed loop in MuJoCo.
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
  method: nlopt
  seed: 1
  global: isres
  global_evaluations: 200
  population: 20        # ten generations in 200 evaluations (NLopt's default, 20 × 10, would be one)
  local: cobyla
  local_evaluations: 100
robustness:
  sigma: 0.10
  draws: 4
confirm:              # the best 3 distinct designs: closed loop in MuJoCo, and the lattice MDP per action
  designs: 3
  mujoco: true
  mdp_sigma: 0.10
