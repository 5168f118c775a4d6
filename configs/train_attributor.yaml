# posetriage train attributor: the shipped error-source classifier (PointBERT-style) with the
# residual input (beyond the paper): the scene cloud plus each point's residual to the model at the
# ICP estimate; configs/train_attributor_cloud.yaml is the paper's input (the cloud alone), the
# pointnet and dgcnn configs the baselines on the same split. The data: the four folders listed in
# configs/train_data.yaml.
#   build/posetriage train attributor --data PROC_A --data SEEN_A --data PROC_B --data SEEN_B --config configs/train_attributor.yaml --out models/attributor.pt
# Absent keys keep these defaults.

model:
  architecture: pointbert        # pointbert, pointnet or dgcnn
  groups: 64                     # pointbert: FPS centres ...
  group_size: 32                 #   ... and their nearest points, one token each
  width: 128                     # token width
  depth: 4                       # transformer blocks (pre-norm, positions re-added at every block)
  heads: 4
  drop_path: 0.1                 # stochastic depth of the last block (linear from 0)
  dropout: 0.5                   # pointnet and dgcnn heads
  knn: 20                        # dgcnn: neighbours of EdgeConv

labels:
  classes: [noise, bad_init, occlusion]   # add none for the 4-class variant
  points: 512                    # N: the first N of the stored 2,048 (farthest-point order)
  input: cloud_residual          # cloud: x, y, z (the paper's); cloud_residual: also each point's
                                 #   distance to the model at the ICP estimate / its diameter
                                 #   (clipped at 0.25), from the stored ICP poses and model clouds

split:
  validation: 0.15
  test: 0.15
  unseen_objects: []             # none: the data configs keep the unseen objects out of the data
  seed: 1

training:
  epochs: 10
  batch_size: 32
  learning_rate: 0.001
  weight_decay: 0.05
  seed: 1
  threads: 1
  # curriculum:                  # with several --data folders: each folder's share of an epoch,
  #   - {epoch: 0, weights: [1.0, 0.0]}    #   linear between the points (the paper raised the share
  #   - {epoch: 20, weights: [0.5, 0.5]}   #   of real samples as training went on)
  # epoch_size: 3000             # examples per epoch under a curriculum

augment:                         # training examples only
  rotate: 3.14159                # rad, uniform turn about the table normal
  scale: 0.1                     # uniform factor in [0.9, 1.1]
  jitter: 0.01                   # sigma, normalised units, clipped at 3 sigma
  dropout: 0.1                   # up to this share of points replaced by copies of one point
