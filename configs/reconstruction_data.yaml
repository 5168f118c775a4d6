# posetriage generate: the training data of the shipped reconstructor (configs/train_reconstructor.yaml).
#   build/posetriage generate --config configs/reconstruction_data.yaml --out DATA --seed 2 --workers 2
# The noise case only (structural artifacts of the depth sensor), every sample with its clean
# cloud of the same view (the ideal depth, the reconstruction target); the same objects as
# configs/train_data_builtin.yaml, whose three YCB meshes the training config holds out. No grasps are run.
# Absent keys keep the built-in defaults (configs/dataset.yaml lists them).

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory

dataset:
  num_samples: 3000
  points: 2048
  chunk_size: 50
  grasp_labels: false
  objects: [cracker_box, sugar_box, mustard_bottle, tomato_soup_can, potted_meat_can, gelatin_box, foam_brick,
            master_chef_can, ycb_cracker_box, ycb_tomato_soup_can, ycb_potted_meat_can]
  case_weights:
    none: 0
    noise: 1
    bad_init: 0
    occlusion: 0
