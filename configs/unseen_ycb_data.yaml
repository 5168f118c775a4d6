# posetriage generate: evaluation data of the seven YCB meshes that no training folder holds
# (configs/train_data.yaml holds them out), for `eval detector|attributor` on objects never seen.
#   build/posetriage generate --config configs/unseen_ycb_data.yaml --seed 23 --out UNSEEN_YCB --workers 2
#   build/posetriage eval attributor --data UNSEEN_YCB --model models/attributor.pt --out REPORT

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory

dataset:
  num_samples: 280
  points: 1024
  chunk_size: 40
  grasp_labels: false
  objects: [ycb_potted_meat_can, ycb_foam_brick, ycb_tennis_ball, ycb_medium_clamp, ycb_strawberry, ycb_master_chef_can, ycb_chips_can]
  case_weights: {none: 1, noise: 1, bad_init: 1, occlusion: 1}
