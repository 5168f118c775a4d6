# posetriage generate: training data over a shape distribution (procedural objects, docs/simulation.md),
# for the attributor and detector on objects never seen; pair it with a dataset of the built-ins and
# the trained-on YCB meshes (both folders go to `train --data`), since a dataset draws its targets
# uniformly from dataset.objects and would otherwise hold almost no built-in object.
#   build/posetriage generate --config configs/train_data_procedural.yaml --out PROC --seed 11 --workers 2
# Held out from training: procedural seeds from 1,000,000 on (a fresh set), and the YCB meshes
# ycb_potted_meat_can, ycb_foam_brick, ycb_tennis_ball, ycb_medium_clamp, ycb_strawberry,
# ycb_master_chef_can and ycb_chips_can (never in any training folder).
# Small objects give fewer crop points, so N is 1,024 (the attributor takes the first 512).

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory
  procedural:
    count: 2000                  # procedural/0 ... procedural/1999
    seed: 0
    families: [superquadric, polytope, composite, extrusion]

dataset:
  num_samples: 800
  points: 1024
  chunk_size: 50
  grasp_labels: false            # most procedural objects have no validated grasp set yet (docs/simulation.md)
  objects: [procedural]          # every configured procedural object
  case_weights: {none: 1, noise: 1, bad_init: 1, occlusion: 1}
