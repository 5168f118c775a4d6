# posetriage benchmark on five YCB meshes (read from configs/run.yaml's objects.mesh_dir,
# ../shared/ycb); the other keys as in configs/benchmark.yaml. The cracker box, tomato soup can
# and potted meat can meshes were in the models' training data; the gelatin box and foam brick
# meshes were not.
#   build/posetriage benchmark --config configs/benchmark_ycb.yaml --out BENCH_DIR

scenes:
  per_case: 25
  objects: [ycb_cracker_box, ycb_tomato_soup_can, ycb_gelatin_box, ycb_potted_meat_can, ycb_foam_brick]
  seed: 190000

models:
  detector_threshold: 0.7
