# posetriage mitigate (and the triage pipeline): how each error case's mitigation runs and what it
# may spend. Every value here is the built-in default; a file may set any subset. Units: metres,
# radians, seconds. The registrations inside (ICP, model index, metrics) are those of the scene
# config (live scenes: --scene-config; recorded samples: the dataset's own config.yaml).
#   build/posetriage mitigate --config configs/mitigation.yaml --data DATA --case bad_init --out REPORT_DIR

budget:                              # limits every mitigation is run with (0: its own limits only)
  max_evaluations: 0                 # ICP runs (BO-ICP) / forward passes (reconstruction)
  max_seconds: 0                     # s of wall time
  max_views: 0                       # new camera viewpoints (next-best-view)

reconstruction:                      # the learned reconstruction for structural noise (paper Sec. III-C-1)
  model: models/reconstructor.pt     # trained by posetriage train reconstructor; relative to the working directory
  start: hypothesis                  # the first round's model prior and ICP start: hypothesis (as the first ICP) or estimate
  keep_better: false                 # keep the failed estimate if it scores higher on the reconstruction
  rounds: 1                          # reconstruct -> register rounds; later rounds condition on the last estimate
  data_starts: false                 # ICP on each reconstruction also from its centroid (yaw_starts turns), the estimate and the hypothesis
  yaw_starts: 4                      # turns about the table normal of the centroid starts
  converged_translation: 0.001       # m, rounds stop once the estimate moves less than this ...
  converged_rotation: 0.00873        # rad, ... and this between two rounds
  max_scene_distance: 0              # m, report failed (estimate unchanged) when D(P -> P_M) on the reconstruction is above; 0 never

noise:                               # which mitigation runs for structural sensor noise
  method: robust_icp                 # robust_icp (no learned part, no prior needed) or reconstruction (learned, the paper's; better from near hypotheses)

robust_icp:                          # noise.method robust_icp: annealed ICP from data-seeded starts, best consensus, then agreement in the image
  schedule: [0.03, 0.015, 0.008, 0.005]  # m, max correspondence distances of the annealing stages (strictly decreasing)
  stage_iterations: 30               # ICP iterations per stage
  yaw_starts: 0                      # starts at the cloud's centroid, turned about the table normal (0: only the estimate and the hypothesis)
  depth_offsets: [0, 0.5]            # those starts pushed from the camera by these multiples of the model's mean radius
  inlier_distance: 0.004             # m, a scene point within this of the model is explained (the consensus score)
  image_evaluations: 400             # cost evaluations of the image search per start (0: no image phase; needs the scene camera)
  image_restarts: 2                  # further searches from each search's result while they improve
  cell_pixels: 4                     # image cells (pixels square) of the silhouette comparison (both silhouettes closed by one cell)
  depth_weight: 0                    # weight of the depth term (0: the silhouette alone; the depths are what the noise corrupts)
  depth_cap: 0.015                   # m, a scene point's depth difference counts at most this
  support_weight: 0.5                # weight of the lowest model point's distance from the table (the simulator's world z = 0, refine's fitted plane); 0 off
  support_cap: 0.01                  # m, that distance counts at most this
  min_consensus: 0                   # report failed (estimate unchanged) below this share explained; 0 never
  # Then, with a movable camera (the wrist camera), the scene camera and the table: views of the
  # target from other directions, and the pose searched for agreement in every image at once
  # (reflections move depth along each camera's own rays; the silhouettes stay).
  views: 3                           # captures (0: none; also capped by budget.max_views)
  view_azimuths: [60, -60, 100, -100, 30, -30, 140, -140]  # deg about the table normal from the scene camera's direction, tried in order
  view_elevation: 50                 # deg above the table, seen from the target
  view_distance: 0.4                 # m from the target's centre
  view_margin: 0.015                 # m, a view keeps points whose rays pass this near the target's bounding sphere
  view_depth_slack: 0.1              # m, and lie within this of that sphere along the ray (reflections reach this far)
  table_clearance: 0.006             # m, points this near the table plane are the table's (below it: a reflection, kept)

bo_icp:                              # BO-ICP for a bad initial hypothesis (paper Sec. III-C-2)
  # Stages: rotation of the start first (model centroid on the scene centroid), then its
  # translation about the best rotation. Each: Latin-hypercube samples, then BO iterations.
  rotation_samples: 20               # random starts of the rotation stage
  rotation_iterations: 35            # BO iterations of the rotation stage
  translation_samples: 20            # random starts of the translation stage
  translation_iterations: 35         # BO iterations of the translation stage (0 and 0 samples skip it)
  # Rotation offsets from the incoming estimate, Z-Y-X angles about axes whose z is the table
  # normal; yaw and roll in +-pi with pitch in +-pi/2 cover every rotation once.
  roll_range: 3.141592654            # rad, roll searched in [-range, range], <= pi
  pitch_range: 1.570796327           # rad, pitch searched in [-range, range], <= pi
  yaw_range: 3.141592654             # rad, yaw searched in [-range, range], <= pi
  translation_min_half_extent: 0.05  # m, least half-extent of the translation box about the scene centroid
  translation_extent_scale: 1        # per axis half-extent = max(minimum, this x the cloud's half-size)
  target_score: 0.6                  # stop once a candidate's F_tau1 - RMSE_inlier reaches this; > 1 never
  patience: 20                       # stop after this many ICP runs without a gain of min_improvement; 0 never
  min_improvement: 0.01              # score units, the gain that resets the patience
  max_evaluations: 0                 # ICP runs in all, final run included; 0 = only the stages limit
  max_seconds: 0                     # s of wall time; 0 = no own limit (the caller's budget still applies)
  xi: 0.01                           # Expected Improvement margin, standardised score units
  refit_every: 5                     # BO iterations between GP hyperparameter refits
  gp_restarts: 1                     # random restarts of each refit (besides the current values)
  gp_fit_evaluations: 40             # log-likelihood evaluations per refit start (L-BFGS)
  acquisition_global_evaluations: 200  # EI evaluations of the global search (DIRECT-L)
  acquisition_local_evaluations: 40  # EI evaluations of the local polish (BOBYQA)
  inner_icp_iterations: 30           # ICP iterations per candidate; the final run uses the icp config
  score_model_points: 512            # model points (an even stride) of the search score; 0 = all
  seed: 1                            # seed of the random starts and GP restarts

# Next-best-view, the mitigation for occlusion (core/mitigation/next_best_view): plan a wrist-camera
# view around the target that the occluders do not block, move there, capture, ICP again.
next_best_view:
  planner: field             # field (TGV velocity field on the hemisphere) or discrete (ray-cast candidates); default field
  max_views: 2               # captures from new viewpoints at most (also capped by the caller's budget); default 2
  max_attempts: 8            # planned view poses asked for per capture; unreachable ones are skipped; default 8
  fuse: false                # true: new target points are added to the first crop (minus occluders); false: they replace it; default false
  crop_margin: 0.02          # m, new target points lie within the model's bounding sphere about the estimate plus this; default 0.02
  table_clearance: 0.008     # m, and at least this high above the table; default 0.008
  occluder_depth: 0.03       # m, an occluder's assumed solid depth behind the surface the camera saw; default 0.03
  occluder_margin: 0.005     # m, points this close to an occluder's solid are not the target's; default 0.005
  min_points: 100            # a view with fewer target points is not used; default 100
  path_spacing: 0.05         # m, fallback views (along the field's path, or the next candidates) are this far apart; default 0.05
  restart_from_hypothesis: true  # ICP on a new view also starts from the first ICP's hypothesis; the better fit wins; default true
  occluders_at_hypothesis: true  # no occluder in front of the estimate: look in front of the hypothesis (an estimate on the occluder has none); default true
  centroid_starts: 0         # ICP on a new view also starts from its centroid (the estimate's rotation, this many turns about the table normal); default 0
  trim_distances: [0.02, 0.01]   # m, then ICP again on the new points within each distance of the model, in turn; default [0.02, 0.01]
  refine_rounds: 3           # crop + ICP rounds per view, each re-finding the occluders around the improved estimate; default 3 (from 3-5 cm hypotheses: 91 % -> 95 % ADD-S < 1 cm on 80 scenes of four objects, about 2.5x the ICP runs; 1 was enough from near hypotheses)
  occluders:                 # what counts as an occluder in a cloud
    cone_margin: 0.03        # m, the line-of-sight cone reaches this far beyond the target's bounding sphere; default 0.03
    depth_margin: 0.015      # m, a point hides the target if this much nearer than the model on its ray; default 0.015
    ray_bin: 0.012           # rad, angular bins of the model's depth seen from the camera; default 0.012
    table_clearance: 0.01    # m, lower points are the table's; default 0.01
    voxel_size: 0.005        # m, downsampling before clustering; default 0.005
    cluster_distance: 0.015  # m, neighbours nearer than this join one cluster; default 0.015
    min_cluster_points: 40   # smaller clusters (after downsampling) are clutter; default 40
    grow_margin: 0.012       # m, growing an occluder to its whole stops this near the model; default 0.012
    grow_reach: 0.3          # m, and this far beyond the part that hides the target; default 0.3
    grow_depth: 0.01         # m, and this far off that part's slab along its thinnest axis; default 0.01
  field:                     # the TGV velocity field and its integration
    radius: 0.4              # m, hemisphere radius about the target centre; default 0.4
    min_elevation: 0.5       # rad above the table the camera never goes below; default 0.5
    equator_band: 0.25       # rad above min_elevation where downward motion is removed; default 0.25
    gain: 0.2                # m moved per step and unit field; default 0.2
    max_step: 0.02           # m, longest step; default 0.02
    stagnation: 0.01         # the view is reached when |v| falls below this (unitless); default 0.01
    max_steps: 150           # integration steps at most; default 150
  discrete:                  # the baseline: candidate views scored by ray-casting the observation
    radius: 0.4              # m, hemisphere radius about the target centre; default 0.4
    elevations: [0.6, 0.85, 1.1, 1.35]  # rad above the table, one ring of views each; default [0.6, 0.85, 1.1, 1.35]
    azimuths: 12             # views per ring; default 12
    include_top: true        # also the view straight down; default true
    voxel_size: 0.01         # m, occupancy voxels of the observation; default 0.01
    surface_margin: 0.012    # m, observed points this near the model do not block; default 0.012
    table_clearance: 0.01    # m, lower observed points do not block; default 0.01
    model_points: 400        # model points ray-cast per view; default 400
  camera:                    # the robot's wrist camera as the view source (robot/view_source)
    max_linear_speed: 0.25   # m/s of the TCP for a camera move; default 0.25
    max_angular_speed: 1.0   # rad/s of the TCP; default 1.0
    rolls: [0, 1.5708, -1.5708, 3.1416]  # rad about the optical axis, tried in turn if a pose is unreachable; default these
    simulate_sensor: true    # simulation: pass the wrist camera's ideal depth through the parametric depth model; default false
    seed: 1                  # its noise seed (the bench uses the scene seed); default 1
