# posetriage generate: the fine-tuning data of the shipped reconstructor (configs/train_reconstructor_wide.yaml).
#   build/posetriage generate --config configs/reconstruction_data_wide.yaml --out DATA --seed 7 --workers 2
# As configs/reconstruction_data.yaml, but each noise sample's hypothesis (which places the model
# cloud the network is conditioned on) is 0-5 cm / 0-35 degrees off: from the paper's near priors
# to beyond the default benchmark protocol's 3-5 cm / 20-35 degrees.
objects:
  mesh_dir: ../shared/ycb        # relative to the working directory

cases:
  hypothesis:
    noise: {translation: [0.0, 0.05], rotation: [0.0, 0.611]}

dataset:
  num_samples: 2000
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
