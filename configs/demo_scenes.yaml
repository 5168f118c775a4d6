# The demo's scenes: the built-in objects only (no mesh folder needed), the default sensor and
# robot (configs/run.yaml documents the sections).

scene:
  target: cracker_box
