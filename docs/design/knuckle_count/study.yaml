# How many knuckles (docs/design.md): the paper's three-knuckle finger beside the two- and
# four-knuckle fingers of docs/fingers.md, each with its second knuckle's α and its proximal moment arm varied.
# Every per-knuckle key follows the count, so each count is a scenario of its own (bases:), and each
# goal gives its angles per count: here each finger's own curl (the paper's pinch for three).
base: ../pinch.yaml
bases:
  2: ../finger2.yaml
  4: ../finger4.yaml
goals:
  - name: curl
    angles_deg: {2: [80, 30], 3: [85, 25, 20], 4: [75, 30, 25, 20]}
variables:
  - {key: finger.knuckles, values: [2, 3, 4]}
  - {key: finger.alpha_per_psi, knuckle: 2, values: [0.2, 0.3, 0.4]}
  - {key: finger.moment_arm_mm, knuckle: 1, values: [0.9, 1.0, 1.2]}
search: {method: grid}
robustness: {sigma: 0.10, draws: 4}
