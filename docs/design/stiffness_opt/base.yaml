# Pinch grasp (paper Fig. 5a) from the neutral pose of Fig. 6a. Every number is docs/DESIGN.md's default.
finger:                          # one description of the finger: the planner, the plant's MJCF and the contact model
  knuckles: 3                    # 1 to 6; every per-knuckle list below has this many entries
  neutral_deg: [50, 0, 0]        # θ0, proximal, middle, distal
  k0_nmm_per_rad: [100, 100, 100] # unpressurised stiffness K0
  alpha_per_psi: 0.3             # K = K0 (1 + α P)
  moment_arm_mm: [1, 1, 1]       # r_j of Eq. 1
  link_length_mm: [50, 35, 25]   # each link's capsule, joint to joint
  link_radius_mm: [8, 7, 6]
  range_min_deg: -20             # the joints' limits (one number: every knuckle)
  range_max_deg: [120, 115, 100]
  pressure_max_psi: 5            # the knuckle's hard limit
  tension_max_n: 150
  sigma: 0.0                     # stiffness uncertainty, fraction of ideal K (paper: 0–0.10)
goal:
  name: pinch
  angles_deg: [85, 25, 20]
  tolerance_deg: 1.0
problem:
  pressure_step_psi: 0.25        # ΔP of one action
  tension_step_n: 1.0            # ΔT of one action
  cost: positive_work            # what the planner minimises: positive_work | eq2 (as printed)
  gamma: 20                      # γ of Eq. 2, N·mm/psi²
planner:
  iterations: 150                # MCTS iterations per real step
  time_per_step_s: 0             # 0: iterations only (deterministic); > 0 adds a wall-time budget
  step_cap: 600                  # real steps before a run is cut off
  cutoff_s: 100                  # the paper's overall cut-off
  seed: 1
                                 # every other planner key at its default: docs/cli.md, "Scenarios"
plant:                           # the MuJoCo ground truth (docs/DESIGN.md §3)
  model: generated               # written from the finger section (docs/DESIGN.md §3); or an MJCF file relative
                                 # to this one: finger.xml is the same finger, finger_spatial.xml routes the tendon over pulleys
  gravity: true                  # along -z; the finger's plane is vertical, its zero pose horizontal
  fill_time_s: 0.05              # hydraulic fill time constant of a knuckle
  dwell_s: 2.0                   # cap on simulated time per executed action
  settle_speed_rad_s: 1.0e-6     # settled: every joint slower than this ...
  settle_hold_s: 0.05            # ... for this long
  noise: per_action              # stiffness error drawn per action (paper) or per_episode
  medium: water                  # the paper's finger works underwater (air: the dry variant)
  stiffening_at_90deg: 0         # knuckle beyond Eq. 1: K rises by this fraction at 90° of deflection
  sealed_psi_per_deg: 0          # a sealed knuckle's pressure rise per degree of flexion (0: pump-held)
  sensor_noise_deg: 0            # joint-angle encoder noise (sd); costs on the true angles, the goal on the readings
render:                          # how episodes are drawn (flags of knuckle render override these)
  width: 1280
  height: 720
  fps: 30
  frames_per_step: 3             # frames per executed step (poses interpolated for display)
  # camera_lookat_m: [0, 0, 0.11]  # set any camera key to leave the model's default side view
  # camera_distance_m: 0.33
  # camera_azimuth_deg: 90
  # camera_elevation_deg: -4
# belief:                        # how the planner's belief follows what it sees (docs/planner.md)
#   estimator: auto              # auto | none | offset | fit | posterior
