# posetriage generate: the seen objects of configs/train_data.yaml with none, noise and occlusion
# hypotheses drawn anywhere from 0-5 cm and 0-35 degrees off (the default protocol draws 3-5 cm and
# 20-35 degrees), no bad_init: near starts such as another estimator's output. A detector trained
# with this folder beside the shipped four did better in the closed loop under both protocols
# (docs/benchmark.md, "near protocol"); it is measured, not shipped.
#   build/posetriage generate --config configs/train_data_wide_starts.yaml --seed 47 --out WIDE --workers 2

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory

cases:
  hypothesis:
    none: {translation: [0.0, 0.05], rotation: [0.0, 0.611]}
    noise: {translation: [0.0, 0.05], rotation: [0.0, 0.611]}
    occlusion: {translation: [0.0, 0.05], rotation: [0.0, 0.611]}

dataset:
  num_samples: 600
  points: 1024
  chunk_size: 50
  grasp_labels: false
  objects: [cracker_box, sugar_box, mustard_bottle, tomato_soup_can, potted_meat_can, gelatin_box, foam_brick,
            master_chef_can, open_tomato_soup_can, open_potted_meat_can,
            ycb_cracker_box, ycb_tomato_soup_can, ycb_gelatin_box, ycb_pear, ycb_hammer]
  case_weights: {none: 1, noise: 1, bad_init: 0, occlusion: 1}
