# posetriage generate: evaluation data of fresh procedural objects (seeds 1,000,000-1,000,099; the
# training data draws from seeds 0-1,999), for `eval detector|attributor` on shapes never seen.
#   build/posetriage generate --config configs/unseen_procedural_data.yaml --seed 23 --out UNSEEN_PROC --workers 2
#   build/posetriage eval attributor --data UNSEEN_PROC --model models/attributor.pt --out REPORT

objects:
  mesh_dir: ../shared/ycb        # relative to the working directory
  procedural:
    count: 100
    seed: 1000000
    families: [superquadric, polytope, composite, extrusion]

dataset:
  num_samples: 240
  points: 1024
  chunk_size: 40
  grasp_labels: false
  objects: [procedural]
  case_weights: {none: 1, noise: 1, bad_init: 1, occlusion: 1}
