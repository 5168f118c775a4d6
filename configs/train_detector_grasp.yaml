# posetriage train detector on grasp outcomes: the failure detector of the models shipped before
# the shape distribution, an MLP on the alignment metrics and the ICP correction (the paper's 14
# features, standardised with the training set's statistics), on configs/train_data_builtin.yaml.
#   build/posetriage train detector --data DATA --config configs/train_detector_grasp.yaml --out DETECTOR
# Absent keys keep these defaults.

model:
  architecture: mlp
  hidden: [32, 32]               # widths of the hidden layers (ReLU)
  dropout: 0.1                   # before the last layer

labels:
  source: grasp                  # grasp: the outcome of the grasp with the ICP estimate (generate --grasp-labels);
                                 # adds: ADD-S below adds_threshold
  adds_threshold: 0.01           # m

split:
  validation: 0.15               # shares of the seen objects' samples
  test: 0.15
  unseen_objects: [ycb_cracker_box, ycb_tomato_soup_can, ycb_potted_meat_can]  # never trained on
  seed: 1

training:
  epochs: 80
  batch_size: 64
  learning_rate: 0.003           # AdamW, cosine decay to 0 over the epochs
  weight_decay: 0.01
  seed: 1
  threads: 1

threshold:                       # the accept threshold on P(success), chosen on the validation set
  false_accept_cost: 1.0         # a failing grasp executed
  false_reject_cost: 1.0         # a needless mitigation
