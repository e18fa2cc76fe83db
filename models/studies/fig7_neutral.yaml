# The paper's Fig. 7 as a design study (docs/design.md): the proximal knuckle's neutral angle of the
# paper's finger, 25° to 60° in 5° steps, judged for the pinch and the wrap together.
base: ../pinch.yaml
goals:
  - {name: pinch, angles_deg: [85, 25, 20]}
  - {name: wrap, angles_deg: [60, 40, 25]}
variables:
  - key: finger.neutral_deg
    knuckle: 1
    range: [25, 60]
    steps: 8
search:
  method: grid
robustness:
  sigma: 0.10          # per-episode stiffness error at which robustness is judged
  draws: 8             # seeded oracle draws per design and goal
