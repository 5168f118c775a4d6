# posetriage generate: the training data of the models shipped before the shape distribution (until
# revision 2c9054c; configs/train_data.yaml now).
#   build/posetriage generate --config configs/train_data_builtin.yaml --out DATA --workers 2
# Eight built-in objects and three scanned YCB meshes (read from objects.mesh_dir; the training
# configs hold the meshes out as objects never seen in training), the four error cases in equal
# shares, a grasp with every plain-ICP estimate. Absent keys keep the built-in defaults
# (configs/dataset.yaml lists them).

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory

dataset:
  num_samples: 4000
  points: 2048
  chunk_size: 50
  grasp_labels: true
  objects: [cracker_box, sugar_box, mustard_bottle, tomato_soup_can, potted_meat_can, gelatin_box, foam_brick,
            master_chef_can, ycb_cracker_box, ycb_tomato_soup_can, ycb_potted_meat_can]
  case_weights:
    none: 1
    noise: 1
    bad_init: 1
    occlusion: 1
