# posetriage benchmark on the YCB meshes of ../shared/ycb that fit the Panda hand (read from
# configs/run.yaml's objects.mesh_dir): all twelve but the master chef can (10.2 cm) and the chips
# can (7.9 cm across; the widest grasp is 7 cm). Their grasps are validated in physics before the
# first pick (robot.grasps of configs/run.yaml). The cracker box, tomato soup can, gelatin box,
# pear and hammer meshes are in the shipped models' training data (configs/train_data.yaml); the
# others are not (configs/benchmark_unseen.yaml has every unseen one). The other keys as in
# configs/benchmark.yaml (the default protocol's hypotheses).
#   build/posetriage benchmark --config configs/benchmark_ycb.yaml --out BENCH_DIR

scenes:
  per_case: 25
  objects: [ycb_cracker_box, ycb_tomato_soup_can, ycb_gelatin_box, ycb_potted_meat_can, ycb_foam_brick,
            ycb_strawberry, ycb_pear, ycb_hammer, ycb_medium_clamp, ycb_tennis_ball]
  seed: 190000

models:
  detector_threshold: 0.9
