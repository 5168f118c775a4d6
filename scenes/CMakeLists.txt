add_library(posetriage_scenes
  object_spec.cpp
  scene_mjcf.cpp
)
target_include_directories(posetriage_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_scenes PUBLIC posetriage_core)
posetriage_target_defaults(posetriage_scenes)
