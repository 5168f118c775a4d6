# posetriage train detector: the shipped failure detector, an MLP on the alignment metrics, the ICP
# correction, the model's diameter and the lengths relative to it (21 features, standardised with
# the training set's statistics), with ADD-S labels (success: ADD-S below adds_threshold), since
# the shape distribution's data has no grasp outcomes (configs/train_detector_grasp.yaml learns
# the grasp outcome instead). The data: the four folders listed in configs/train_data.yaml.
#   build/posetriage train detector --data PROC_A --data SEEN_A --data PROC_B --data SEEN_B --config configs/train_detector.yaml --out models/detector.pt
# Absent keys keep these defaults.

model:
  architecture: mlp
  hidden: [64, 64]               # widths of the hidden layers (ReLU)
  dropout: 0.1                   # before the last layer

labels:
  source: adds                   # grasp: the outcome of the grasp with the ICP estimate (generate --grasp-labels);
                                 # adds: ADD-S below adds_threshold
  adds_threshold: 0.01           # m
  features: metrics_scale        # metrics: the paper's 14 (absolute); scale_free: the lengths over
                                 #   the model's diameter instead; metrics_scale: both, with the diameter

split:
  validation: 0.15               # shares of the seen objects' samples
  test: 0.15
  unseen_objects: []             # none: the data configs keep the unseen objects out of the data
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
