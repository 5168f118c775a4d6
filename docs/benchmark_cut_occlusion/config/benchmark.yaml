# posetriage benchmark: the closed loop against the alternatives on the very same scenes (the
# paper's Table III). Every value here is the built-in default; a file may set any subset.
# The initial hypotheses follow the scene config's cases.hypothesis (the default protocol: they
# need estimating); configs/benchmark_near.yaml is the near protocol of the paper's setup.
#   build/posetriage benchmark --config configs/benchmark.yaml --out BENCH_DIR [--scenes N] [--backend remote]

scenes:
  config: configs/run.yaml     # scene, sensor, robot, registration and dataset sections; relative to the working directory
  per_case: 100                # scenes per error case (--scenes overrides)
  cases: [occlusion]
  # Targets in turn (scene j: objects[j % count]); catalog names. Left out: the master chef can
  # (no grasp of the 8 cm hand fits it) and the opened cans (not in the models' training data).
  objects: [cracker_box, sugar_box, mustard_bottle, tomato_soup_can, potted_meat_can, gelatin_box, foam_brick]
  seed: 90000                  # scene j of case c: seed + 10000 c + j (none 0, noise 1, bad_init 2, occlusion 3)
  # hypothesis:                # the initial hypotheses' offsets per case, as cases.hypothesis of the
  #                            # scene config (its values when absent; configs/benchmark_near.yaml)

# Compared on every scene, in this order: the initial hypothesis itself (no estimation); plain
# ICP; the full loop; FPFH + RANSAC refined by ICP; the loop with ground-truth attribution; every
# mitigation, the best by overlap score.
methods: [posetriage, oracle, always_mitigate]

models:
  detector: models/detector.pt       # relative to the working directory
  attributor: models/attributor.pt
  detector_threshold: 0.9            # accept at P(success) >= this (< 0: the model file's own); chosen on seeds 50000+

mitigation:
  config: configs/mitigation.yaml    # robust_icp for noise, BO-ICP, next-best-view and their budget

pipeline:
  max_rounds: 2                # K: mitigation rounds at most per scene (0: the detector only gates: a rejected estimate is not grasped)
  min_attribution: 0.5         # a top attribution probability below this is uncertain...
  uncertain: top2              # ...then: top2 (the two most likely sources in turn) or give_up
  exhausted: grasp             # still rejected after K rounds: grasp (the last estimate) or give_up
  # The model at an estimate against the scene camera's depth image, beside the detector: an
  # accepted estimate is rejected when more than max_occluded of the model's near side is hidden
  # by something in front (until a mitigation has taken another view), or more than
  # max_seen_through of its points lie where the camera saw farther (1: off), by > tolerance (m).
  visibility: {enabled: true, tolerance: 0.01, max_seen_through: 1.0, max_occluded: 0.12}

scoring:
  adds_threshold: 0.01         # m: "ADD-S success" beside grasp success
  auc_max: 0.1                 # m: range of the ADD-S accuracy curve whose area is reported
  grasp: true                  # execute the grasps (false: pose figures only)
