# posetriage run and robot-server: one pick. Same sections as configs/render.yaml (scene, sensor,
# stereo, cases, objects, simulation) and configs/icp.yaml (icp, model_index, metrics, model);
# the robot section (safety limits, the robot server); absent keys keep the built-in defaults.

scene:
  target: cracker_box            # what to pick (--object overrides)

objects:
  mesh_dir: ../shared/ycb        # folder of mesh objects, relative to the working directory

robot:
  safety:                        # checked by the client before sending and again where it executes
    workspace_min: [-0.45, -0.45, 0.0]   # m, TCP position box in the world frame (table top at z = 0)
    workspace_max: [0.45, 0.45, 0.7]
    max_linear_speed: 0.5        # m/s of the TCP
    max_angular_speed: 2.0       # rad/s of the TCP
    max_grip_force: 70           # N
  hand:                          # the built-in arm's parallel-jaw hand; remote: the real gripper's
    max_opening: 0.08            # m between the jaws fully open (the Panda hand's); the widest grasp is 1 cm less
  grasps:                        # a mesh object's grasps, validated in physics before its first pick (docs/grasps.md)
    validate: true               # false: plan from the sampled antipodal grasps as they are
    cache_dir: build/grasp_sets  # validated sets kept here, relative to the working directory ("": in memory only)
  # arm:                         # an arm from an MJCF file instead of the built-in one
  #   mjcf: path/to/arm.xml      # a <mujoco> document; the files of its folder are loaded with it
  #   joints: [j1, j2, j3, j4, j5, j6, j7]            # hinge joints, base to flange
  #   servos: [s1, s2, s3, s4, s5, s6, s7]            # their position actuators
  #   fingers: [left_joint, right_joint]              # slide joints, 0 = closed
  #   finger_motors: [left_force, right_force]        # force actuators (N, positive closes)
  #   pads: [left_pad, right_pad]                     # finger geoms that hold the object
  #   tcp_site: tcp              # between the fingertips: z along the approach, y across the jaws
  #   wrist_camera: wrist_camera
  #   base_body: base            # the arm's root body (its geoms and all below are the arm's)
  #   ready: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]  # rad, the start pose
  #   max_speed: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]  # rad/s per joint
  #   max_opening: 0.08          # m (the planner's, instead of robot.hand's)
  # task:                        # a real robot (its server answers prepare with UNSUPPORTED): the pick
  #   object: cracker_box        # catalog name of the target (--object overrides)
  #   object_id: 1
  #   region_centre: [0.0, 0.0, 0]   # m, world: the vertical cylinder the crop keeps (z ignored)
  #   region_radius: 0.15        # m
  #   region_z: [0.0, 0.35, 0]   # m, world: its bottom and top (third number ignored)
  #   hypothesis:                # the initial pose of the object in the world (matrix: or translation: + rotation_xyzw:)
  #     translation: [0.0, 0.0, 0.105]
  #     rotation_xyzw: [0, 0, 0, 1]
  remote:                        # --backend remote
    endpoint: tcp://127.0.0.1:5555   # the robot server (--endpoint overrides)
    timeout: 10                  # s for a reply to a call that does not move
    motion_timeout: 60           # s for move_to, gripper, prepare (hold: plus its duration)
