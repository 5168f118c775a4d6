# posetriage mitigate (and the triage pipeline): how each error case's mitigation runs and what it
# may spend. Every value here is the built-in default; a file may set any subset. Units: metres,
# radians, seconds. The icp, model_index, metrics and model sections of configs/icp.yaml may be
# added to change the registrations inside (their defaults otherwise).
#   build/posetriage mitigate --config configs/mitigation.yaml --data DATA --case bad_init --out REPORT_DIR

budget:                              # limits every mitigation is run with (0: its own limits only)
  max_evaluations: 0                 # ICP runs (BO-ICP) / forward passes (reconstruction)
  max_seconds: 0                     # s of wall time
  max_views: 0                       # new camera viewpoints (next-best-view)

reconstruction:                      # the learned reconstruction for structural noise (paper Sec. III-C-1)
  model: models/reconstructor.pt     # trained by posetriage train reconstructor; relative to the working directory
  start: hypothesis                  # ICP on the reconstruction starts from: hypothesis (as the first ICP) or estimate
  keep_better: false                 # keep the failed estimate if it scores higher on the reconstruction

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
