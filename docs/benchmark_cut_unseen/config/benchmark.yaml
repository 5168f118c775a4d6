# posetriage benchmark on the seven YCB meshes the shipped models never saw in training (held out
# by configs/train_data.yaml; read from configs/run.yaml's objects.mesh_dir, ../shared/ycb): a
# user's objects are always unseen. The default protocol; the other keys as in
# configs/benchmark.yaml.
#   build/posetriage benchmark --config configs/benchmark_unseen.yaml --out BENCH_DIR

scenes:
  per_case: 25
  objects: [ycb_potted_meat_can, ycb_foam_brick, ycb_tennis_ball, ycb_medium_clamp, ycb_strawberry,
            ycb_master_chef_can, ycb_chips_can]
  seed: 290000

methods: [hypothesis, icp, posetriage, oracle]
