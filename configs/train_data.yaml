# posetriage generate: the seen objects' half of the training data of the shipped detector and
# attributor; the other half is the shape distribution of configs/train_data_procedural.yaml
# (2,000 procedural objects). The shipped models were trained on four folders, two of each
# (docs/learning.md gives the train commands):
#   build/posetriage generate --config configs/train_data.yaml --seed 43 --out SEEN_A --workers 2
#   build/posetriage generate --config configs/train_data.yaml --num 400 --seed 23 --out SEEN_B --workers 2
#   build/posetriage generate --config configs/train_data_procedural.yaml --num 2000 --seed 41 --out PROC_A --workers 2
#   build/posetriage generate --config configs/train_data_procedural.yaml --seed 11 --out PROC_B --workers 2
# Ten built-in objects and five YCB meshes (read from objects.mesh_dir), the four error cases in
# equal shares. Held out from all training (evaluated as objects never seen): the YCB meshes
# ycb_potted_meat_can, ycb_foam_brick, ycb_tennis_ball, ycb_medium_clamp, ycb_strawberry,
# ycb_master_chef_can and ycb_chips_can, and the procedural seeds from 1,000,000 on.
# No grasp labels: most procedural objects have no validated grasp set yet, so the detector learns
# ADD-S below 1 cm (configs/train_detector.yaml). N is 1,024 as for the small procedural
# objects (the attributor takes the first 512).

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory

dataset:
  num_samples: 1000
  points: 1024
  chunk_size: 50
  grasp_labels: false
  objects: [cracker_box, sugar_box, mustard_bottle, tomato_soup_can, potted_meat_can, gelatin_box, foam_brick,
            master_chef_can, open_tomato_soup_can, open_potted_meat_can,
            ycb_cracker_box, ycb_tomato_soup_can, ycb_gelatin_box, ycb_pear, ycb_hammer]
  case_weights: {none: 1, noise: 1, bad_init: 1, occlusion: 1}
