builtin:
  - {name: cracker_box, shape: box, size: [0.060, 0.158, 0.210], mass: 0.411, friction: 0.5, rgba: [0.85, 0.20, 0.10, 1]}
  - {name: tomato_soup_can, shape: cylinder, diameter: 0.066, height: 0.101, mass: 0.349, friction: 0.8, rgba: [0.80, 0.15, 0.15, 1]}
  - {name: open_tomato_soup_can, shape: open_cylinder, diameter: 0.066, height: 0.101, wall: 0.004, mass: 0.100, friction: 0.8, rgba: [0.80, 0.15, 0.15, 1]}
mesh:
  - {name: ycb_foam_brick, mesh: 061_foam_brick, mass: 0.028, friction: 0.5, rgba: [0.80, 0.20, 0.20, 1]}
