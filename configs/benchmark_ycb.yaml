# posetriage benchmark on five YCB meshes (read from configs/run.yaml's objects.mesh_dir,
# ../shared/ycb); the other keys as in configs/benchmark.yaml. The cracker box, tomato soup can
# and gelatin box meshes are in the shipped models' training data (configs/train_data.yaml); the
# potted meat can and foam brick meshes are not (configs/benchmark_unseen.yaml has every unseen one).
#   build/posetriage benchmark --config configs/benchmark_ycb.yaml --out BENCH_DIR

scenes:
  per_case: 25
  objects: [ycb_cracker_box, ycb_tomato_soup_can, ycb_gelatin_box, ycb_potted_meat_can, ycb_foam_brick]
  seed: 190000

models:
  detector_threshold: 0.9
