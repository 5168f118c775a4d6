# posetriage register: point-to-point ICP of an object model to one scene cloud.
# Every value here is the built-in default; a file may set any subset. Units: metres, radians.

icp:
  max_correspondence_distance: 0.05  # m, model/scene pairs farther apart than this are ignored
  max_iterations: 100                # hard cap on ICP iterations
  translation_tolerance: 1.0e-5      # m, converged when one step moves less than this...
  rotation_tolerance: 1.0e-4         # rad, ...and turns less than this
  relative_rmse_tolerance: 1.0e-5    # or when one step changes the pairs' RMSE by less than this fraction
  voxel_size: 0.003                  # m, scene voxel downsampling inside ICP; 0 disables it
  min_correspondences: 10            # fewer pairs than this stops ICP (status too_few_correspondences)
  direction: scene_to_model          # scene_to_model (unbiased on partial views) or model_to_scene

model_index:                         # per-object nearest-point grid, built once per model
  grid_resolution: 0.003             # m, grid cell edge
  grid_margin: 0.03                  # m, reach of the grid beyond the model's bounds
  max_grid_cells: 4000000            # the resolution is coarsened to stay below this many cells

metrics:                             # alignment metrics of the paper, Sec. III-B
  fitness_threshold_1: 0.01          # m, tau_1 of fitness F_tau1
  fitness_threshold_2: 0.02          # m, tau_2 of fitness F_tau2
  rmse_inlier_threshold: 0.005       # m, tau_3 of RMSE_inlier (about 2.5 sigma of depth noise at 1 m)

model:
  points: 2048                       # surface samples drawn from a mesh model (clouds are used as is)
  seed: 1                            # seed of that sampling
