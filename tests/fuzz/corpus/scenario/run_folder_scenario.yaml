finger:
  neutral_deg: [50, 0, 0]
  k0_nmm_per_rad: [100, 100, 100]
  alpha_per_psi: 0.3
  moment_arm_mm: [1, 1, 1]
  pressure_max_psi: 5
  tension_max_n: 150
  sigma: 0
goal:
  name: "pinch"
  angles_deg: [85, 25, 20]
  tolerance_deg: 1
problem:
  pressure_step_psi: 0.25
  tension_step_n: 1
  cost: positive_work
  gamma: 20
planner:
  iterations: 150
  time_per_step_s: 0
  exploration: 2
  tree_depth: 30
  rollout: greedy
  epsilon: 0.1
  rollout_depth: 250
  noise: expected
  terminal_penalty_per_deg: 10
  step_penalty_nmm: 0.01
  backup: min
  step_cap: 600
  cutoff_s: 100
  seed: 1
  offset_drift_deg: 0.2
plant:
  model: "/opt/knuckle/models/finger.xml"
  gravity: true
  fill_time_s: 0.05
  dwell_s: 2
  settle_speed_rad_s: 1e-06
  settle_hold_s: 0.05
  noise: per_action
render:
  width: 1280
  height: 720
  fps: 30
  frames_per_step: 3
belief:
  estimator: "auto"
