# posetriage generate: a training dataset over the built-in objects and the four error cases.
# The sections of configs/render.yaml (scene, sensor, stereo, cases, objects, simulation) and of
# configs/icp.yaml (icp, model_index, metrics, model) may be given here too; absent keys keep the
# built-in defaults. Units: metres, radians (fovy in degrees).

objects:
  mesh_dir: ../shared/ycb        # folder of mesh objects, relative to the working directory
  procedural:                    # random objects procedural/<seed> (docs/simulation.md)
    count: 0                     # how many the catalog lists: the first `count` seeds from `seed` of the families
    seed: 0                      # first seed of the range (another range for held-out objects)
    families: [superquadric, polytope, composite, extrusion]
    cache_dir: ''                # their generated files; '': <temp>/posetriage_procedural

model:                           # the model cloud P_M of every object, for the data and the loop alike
  points: 2048                   # area-uniform surface samples of each object's mesh
  seed: 1

dataset:
  num_samples: 1000              # sample indices 0 .. num_samples - 1 (--num overrides)
  points: 2048                   # N: scene and clean clouds resampled to this many points (FPS)
  chunk_size: 20                 # samples committed together (one BOP scene folder each)
  depth_scale: 0.1               # mm per unit of the BOP depth PNGs
  isolated_radius: 0.005         # m: scene points with fewer than isolated_neighbours others this close are dropped
  isolated_neighbours: 6         #   before sampling (flying pixels, speckle; FPS would favour them)
  grasp_labels: false            # grasp with each plain-ICP estimate in the simulated arm (--grasp-labels)
  # Targets, drawn uniformly. The entry `procedural` stands for every configured procedural object
  # (objects.procedural); any procedural/<seed> may be named too, configured or not.
  objects: [cracker_box, sugar_box, master_chef_can, mustard_bottle, tomato_soup_can, potted_meat_can]
  case_weights:                  # share of each error case (normalised)
    none: 1
    noise: 1
    bad_init: 1
    occlusion: 1
