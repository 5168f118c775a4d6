# posetriage train reconstructor, fine-tuning: the shipped reconstructor (configs/train_reconstructor.yaml)
# trained further on noise samples whose model prior is 0-5 cm / 0-35 degrees off
# (configs/reconstruction_data_wide.yaml), so the network stops taking the placed model for the truth.
#   build/posetriage train reconstructor --data DATA --config configs/train_reconstructor_wide.yaml --out models/reconstructor.pt
# Absent keys keep these defaults.

model:
  architecture: reconstructor
  groups: 128                    # I: FPS centres of the scene cloud ...
  group_size: 32                 #   ... and their nearest points, one token each (mini-PointNet)
  width: 128                     # token width
  depth: 3                       # transformer encoder blocks (pre-norm, positions re-added at every block)
  decoder_depth: 2               # transformer decoder blocks
  heads: 4
  knn: 16                        # DGCNN (EdgeConv 64-64) neighbours on the model cloud
  proxies: 64                    # J: model-cloud proxies picked by FPS
  propagation: 3                 # K: nearest centres whose displacements move every other point
  drop_path: 0.0                 # stochastic depth of every block

labels:
  cases: [noise]                 # the error cases whose (scene, clean) pairs it learns from
  points: 1024                   # N: the first N of the stored 2,048 (farthest-point order); all 2,048 are moved
  model_points: 512              # M: the first M of the stored model cloud, placed by the initial hypothesis

split:
  validation: 0.15
  test: 0.15
  unseen_objects: [ycb_cracker_box, ycb_tomato_soup_can, ycb_potted_meat_can]
  seed: 1

training:
  epochs: 2
  batch_size: 16
  learning_rate: 0.00025
  weight_decay: 0.01
  seed: 1
  threads: 2
  init: models/reconstructor.pt  # the weights it starts from (same architecture and sizes)
