robot:
  safety:
    max_grip_force: 40
    workspace_min: [-0.4, -0.4, 0.0]
    workspace_max: [0.4, 0.4, 0.6]
  remote:
    endpoint: tcp://10.0.0.2:5555
    timeout: 5
  hand:
    max_opening: 0.08
  task:
    object: sugar_box
    object_id: 3
    region_centre: [0.1, -0.05, 0]
    region_radius: 0.12
    region_z: [0.0, 0.3, 0]
    hypothesis:
      translation: [0.1, -0.05, 0.09]
      rotation_xyzw: [0, 0, 0.7071067811865476, 0.7071067811865476]
