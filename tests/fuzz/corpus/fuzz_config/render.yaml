# posetriage render / icp-baseline: simulated scenes of the four error cases.
# Every value here is the built-in default (except objects.mesh_dir); a file may set any subset.
# Units: metres, radians (fovy in degrees), seconds.

scene:
  target: cracker_box            # catalog name of the target (scenes/objects.yaml, or objects.catalog)
  distractors: []                # catalog names distractors are drawn from
  distractor_count: 0            # distractors per scene, placed 22-30 cm away on the far side
  position_jitter: 0.03          # m, +- jitter of the target on the table round its nominal pose
  yaw_jitter: 0.5                # rad, +- jitter about the vertical
  camera_distance_min: 0.55      # m, camera to target
  camera_distance_max: 0.75      # m
  camera_elevation_min: 0.6      # rad above the table
  camera_elevation_max: 1.0      # rad
  fovy: 45                       # degrees, vertical field of view
  width: 640                     # pixels
  height: 480                    # pixels
  baseline: 0.05                 # m, camera to projector (stereo shadow, disparity quantisation)

sensor:                          # the parametric depth sensor, stages in this order
  model: parametric              # parametric (below) or stereo (the active-stereo model, section stereo)
  lateral_noise: true            # Nguyen et al. 2012: sigma_L = 0.8 + 0.035 theta/(pi/2 - theta) px
  axial_noise: true              # sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001/sqrt(z) theta^2/(pi/2 - theta)^2 m
  quantization: true             # disparity f b / z rounded to `subpixel`
  subpixel: 0.125                # px
  flying_pixels: true            # mixed depths at depth edges
  discontinuity: 0.02            # m, depth jump that counts as an edge
  flying_probability: 0.5        # chance an edge pixel gets a mixed depth
  dropout: true                  # missing pixels
  dropout_base: 0.002            # chance anywhere
  dropout_angle: 1.15            # rad, incidence angle where angular dropout starts
  dropout_grazing: 0.9           # chance at 90 degrees incidence
  stereo_shadow: true            # drop what the projector cannot see
  shadow_tolerance: 0.01         # m, depth slack of the shadow test
  min_range: 0.2                 # m
  max_range: 3.0                 # m

stereo:                          # the active-stereo model: dot projector, IR pair, semi-global matching
  preset: fast                   # fast (640x360, f 460, b 5.45 cm), d415 (1280x720, f 920), d435 (848x480, f 430, b 5 cm)
  pattern_density: 0.12          # share of projector pixels that are dots
  projector_power: 70            # dot irradiance at 1 m, 8-bit units
  ambient: 12                    # ambient infrared, 8-bit units
  albedo: 0.8                    # infrared albedo of every surface
  speckle_sigma: 0.027           # multiplicative speckle, mean 1
  thermal_sigma: 0.25            # additive noise, 8-bit units
  min_signal: 4                  # 8-bit units: darker 7x7 neighbourhoods give no depth
  min_depth: 0.2                 # m
  max_depth: 10.0                # m
  rectification_x: 0.05          # px RMS, the unit's horizontal rectification residual (depth bias ~ z^2)
  rectification_y: 0.3           # px RMS, its vertical residual (misaligned rows: noisier matching)
  unit_seed: 1                   # which simulated camera unit, i.e. which residual field
  max_disparity: 128             # px searched
  census_window: 7               # px
  aggregation_window: 7          # px
  p1: 8                          # SGM penalty for a 1 px disparity change, per unit block area
  p2: 32                         # SGM penalty for larger changes, per unit block area
  uniqueness: 0.15               # the best cost must beat the runner-up by this fraction
  lr_max_difference: 1           # px, left-right consistency
  median: true                   # 3x3 median filter
  threads: 1                     # threads per frame for matching and IR synthesis (same result for any count)

cases:
  # The initial hypothesis per case: the true pose turned about the object's centre by an angle
  # drawn uniformly in rotation [min, max] (rad) about a random axis and moved by a distance drawn
  # uniformly in translation [min, max] (m) in a random direction. The default protocol starts
  # none / noise / occlusion far enough that grasping at the hypothesis mostly fails, yet inside
  # ICP's basin on clean data; configs/benchmark_near.yaml has the near protocol (<= 1 cm, 10 deg).
  hypothesis:
    none:      {translation: [0.03, 0.05], rotation: [0.349, 0.611]}      # 3-5 cm, 20-35 deg
    noise:     {translation: [0.03, 0.05], rotation: [0.349, 0.611]}
    occlusion: {translation: [0.03, 0.05], rotation: [0.349, 0.611]}
    bad_init:  {translation: [0.15, 0.30], rotation: [1.571, 3.1416]}     # 15-30 cm, 90-180 deg
  visible_min: 0.15              # occlusion: visible fraction of the target, lowest
  visible_max: 0.60              # occlusion: highest
  occlusion_attempts: 40         # occluder placements tried before giving up
  noise:                         # structural artifacts of reflective patches (the "noise" case)
    patches_min: 3               # reflective patches on the target's visible surface
    patches_max: 5
    radius_min: 0.05             # m, patch radius (irregular outline)
    radius_max: 0.10
    displacement_min: 0.025      # m, coherent depth shift of a patch along the rays
    displacement_max: 0.045
    nearer_probability: 0.5      # chance a patch appears in front of the surface instead of behind it
    hole_probability: 0.15       # chance a patch pixel has no depth
    outlier_probability: 0.05    # chance a patch pixel is a speckle outlier
    outlier_range: 0.15          # m, outliers spread +- this along the ray
    shifted_patches_min: 3       # the paper's augmentation: patches of target points translated
    shifted_patches_max: 5
    shift_radius_min: 0.03       # m
    shift_radius_max: 0.06
    shift_min: 0.025             # m, translation length
    shift_max: 0.045

objects:
  catalog: ""                    # extra object catalog (YAML, same layout as scenes/objects.yaml)
  mesh_dir: ../shared/ycb        # folder of mesh objects, relative to the working directory

simulation:
  settle_time: 1.0               # s of physics before rendering
  occluder_scale: 1.2            # occluder width relative to the target's footprint
  crop_margin: 0.08              # m, target crop reaches this far beyond the target's footprint and top
  crop_floor: 0.004              # m, target crop starts this high above the table
