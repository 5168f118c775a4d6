# posetriage's object catalog: YCB objects with their published sizes and masses (Calli et al.,
# "The YCB object and model set", 2015). Built-in shapes need no download; `mesh` entries name a
# folder of the configured mesh directory holding visual.obj and collision.obj (../shared/ycb).
# size: box edge lengths x y z, or cylinder diameter and height (m). mass in kg. grasps (any
# entry, optional): a grasp file (relative to the working directory) whose grasps replace or rank
# ahead of the object's own; `posetriage grasps` writes one (docs/grasps.md).

builtin:
  - {name: master_chef_can,  shape: cylinder, diameter: 0.102, height: 0.139, mass: 0.414, friction: 0.5, rgba: [0.15, 0.30, 0.65, 1]}
  - {name: cracker_box,      shape: box, size: [0.060, 0.158, 0.210], mass: 0.411, friction: 0.5, rgba: [0.85, 0.20, 0.10, 1]}
  - {name: sugar_box,        shape: box, size: [0.038, 0.089, 0.175], mass: 0.514, friction: 0.5, rgba: [0.95, 0.90, 0.40, 1]}
  - {name: tomato_soup_can,  shape: cylinder, diameter: 0.066, height: 0.101, mass: 0.349, friction: 0.8, rgba: [0.80, 0.15, 0.15, 1]}
  # The paper's opened cans: no lid, a metal interior (reflective in the noise case). The potted
  # meat can's rounded-rectangle body is approximated by a cylinder of the same footprint area.
  - {name: open_tomato_soup_can, shape: open_cylinder, diameter: 0.066, height: 0.101, wall: 0.004, mass: 0.100, friction: 0.8, rgba: [0.80, 0.15, 0.15, 1]}
  - {name: open_potted_meat_can, shape: open_cylinder, diameter: 0.079, height: 0.082, wall: 0.004, mass: 0.100, friction: 0.6, rgba: [0.25, 0.35, 0.75, 1]}
  # The bottle's rounded body approximated by its bounding box.
  - {name: mustard_bottle,   shape: box, size: [0.050, 0.085, 0.175], mass: 0.603, friction: 0.5, rgba: [0.95, 0.80, 0.10, 1]}
  - {name: gelatin_box,      shape: box, size: [0.028, 0.085, 0.073], mass: 0.097, friction: 0.3, rgba: [0.90, 0.45, 0.55, 1]}
  - {name: potted_meat_can,  shape: box, size: [0.050, 0.097, 0.082], mass: 0.370, friction: 0.6, rgba: [0.25, 0.35, 0.75, 1]}
  - {name: foam_brick,       shape: box, size: [0.050, 0.075, 0.050], mass: 0.028, friction: 0.5, rgba: [0.80, 0.20, 0.20, 1]}

mesh:
  - {name: ycb_master_chef_can,  mesh: 002_master_chef_can,  mass: 0.404, friction: 0.5, rgba: [0.15, 0.30, 0.65, 1]}
  - {name: ycb_cracker_box,      mesh: 003_cracker_box,      mass: 0.411, friction: 0.5, rgba: [0.85, 0.20, 0.10, 1]}
  - {name: ycb_tomato_soup_can,  mesh: 005_tomato_soup_can,  mass: 0.349, friction: 0.8, rgba: [0.80, 0.15, 0.15, 1]}
  - {name: ycb_gelatin_box,      mesh: 009_gelatin_box,      mass: 0.097, friction: 0.3, rgba: [0.90, 0.45, 0.55, 1]}
  - {name: ycb_potted_meat_can,  mesh: 010_potted_meat_can,  mass: 0.370, friction: 0.6, rgba: [0.25, 0.35, 0.75, 1]}
  - {name: ycb_foam_brick,       mesh: 061_foam_brick,       mass: 0.028, friction: 0.5, rgba: [0.80, 0.20, 0.20, 1]}
  # Other shapes, in a coarse form (visual.obj is the convex decomposition; origins off-centre).
  - {name: ycb_chips_can,        mesh: 001_chips_can,        mass: 0.205, friction: 0.5, rgba: [0.85, 0.75, 0.20, 1]}
  - {name: ycb_strawberry,       mesh: 012_strawberry,       mass: 0.018, friction: 0.5, rgba: [0.85, 0.10, 0.15, 1]}
  - {name: ycb_pear,             mesh: 016_pear,             mass: 0.049, friction: 0.6, rgba: [0.75, 0.80, 0.25, 1]}
  - {name: ycb_hammer,           mesh: 048_hammer,           mass: 0.665, friction: 1.0, rgba: [0.45, 0.35, 0.30, 1]}
  - {name: ycb_medium_clamp,     mesh: 050_medium_clamp,     mass: 0.059, friction: 0.6, rgba: [0.90, 0.50, 0.10, 1]}
  - {name: ycb_tennis_ball,      mesh: 056_tennis_ball,      mass: 0.058, friction: 0.8, rgba: [0.80, 0.90, 0.20, 1]}
