add_library(posetriage_scenes
  collision_parts.cpp
  object_spec.cpp
  procedural.cpp
  scene_mjcf.cpp
)
target_include_directories(posetriage_scenes PUBLIC ${PROJECT_SOURCE_DIR})
# Qhull: the convex hull of every collision part, as MuJoCo collides it.
find_package(Qhull CONFIG REQUIRED)
target_link_libraries(posetriage_scenes PUBLIC posetriage_io PRIVATE Qhull::qhull_r)
posetriage_target_defaults(posetriage_scenes)
