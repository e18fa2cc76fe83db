# A gripper of two 4-knuckle fingers (docs/gripper.md, docs/fingers.md): models/finger4.yaml's finger and
# goal on the paper's palm, holding a ball. The MJCF is written from the finger section.
finger:
  knuckles: 4
  neutral_deg: [40, 0, 0, 0]     # θ0, proximal, middle1, middle2, distal
  k0_nmm_per_rad: [100, 100, 100, 80]  # the distal knuckle's is its table's K at 0 psi
  alpha_per_psi: 0.3             # one number: every knuckle (the distal one's is its table's)
  stiffness_maps:                # per knuckle: linear, or a bench table (interpolated, constant beyond)
    - linear
    - linear
    - linear
    - {p_psi: [0, 1, 2, 3, 4, 5], k_nmm_per_rad: [80, 95, 115, 140, 170, 205], sigma: 0.05, interp: monotone}
  moment_arm_mm: [1, 1, 1, 1]
  link_length_mm: [45, 35, 28, 20]
  link_radius_mm: [8, 7, 6, 5]
  range_min_deg: -20
  range_max_deg: [120, 115, 110, 100]
  pressure_max_psi: 5
  tension_max_n: 150
  sigma: 0.0
goal:
  name: curl
  angles_deg: [75, 30, 25, 20]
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
belief:                          # how the planner's belief follows what it sees (docs/planner.md)
  estimator: none                # the nominal model: contact, not the pose, ends the gripper's approach,
                                 # and correcting the links' sag toward the pose band cost the wrap 15 % more
plant:                           # the MuJoCo ground truth (docs/DESIGN.md §3)
  model: generated               # two fingers on a palm, an object on a table, written from the finger section
                                 # (docs/DESIGN.md §3); gripper.xml is the same model as a file
  gravity: true                  # along -z; the finger's plane is vertical
  fill_time_s: 0.05              # hydraulic fill time constant of a knuckle
  dwell_s: 2.0                   # cap on simulated time per executed action
  settle_speed_rad_s: 1.0e-6     # settled: every joint slower than this ...
  settle_hold_s: 0.05            # ... for this long
  noise: per_episode             # each knuckle of each finger its own error (a grasp is short)
  medium: air                    # in air: the objects are light foam (100 kg/m³) that would float in water,
                                 # and their full weight is the harder test of a hold (docs/physics.md)
gripper:
  gap_mm: 75                     # between the finger bases on the palm
  object: ball                   # ball (sphere) | can (cylinder lying across the fingers' plane) | box | none
  object_radius_mm: 10
  object_length_mm: 40           # the can's and the box's length
  object_depth_mm: 100              # object centre below the finger bases
  object_offset_mm: 0            # the object's centre off the centre line, towards the right finger
  object_density: 100            # kg/m^3, foam
  friction: 1.0                  # sliding friction of the links and the object
  control: closed_loop           # closed_loop: each finger replans on its angles and touch, then squeezes
                                 # until friction carries hold_margin x the weight | open_loop: the plan as is
  touch_sensors: true            # the closed loop reads each link's contact sensor (else angles only)
  hold_margin: 3                 # how many times the object's weight friction must carry
  lift_mm: 50                    # the palm's lift after the last step
  lift_time_s: 1.0
  hold_s: 0.5                    # held still after the lift before judging
  max_slip_mm: 10                # held: the object rose with the palm to within this
