# posetriage run: one pick in simulation. Same sections as configs/render.yaml (scene, sensor,
# stereo, cases, objects, simulation) and configs/icp.yaml (icp, model_index, metrics, model);
# absent keys keep the built-in defaults.

scene:
  target: cracker_box            # what to pick (--object overrides)

objects:
  mesh_dir: ../shared/ycb        # folder of mesh objects, relative to the working directory
