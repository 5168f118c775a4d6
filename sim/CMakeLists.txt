add_library(posetriage_sim
  active_stereo.cpp
  artifacts.cpp
  depth_sensor.cpp
  error_case.cpp
  mujoco_error.cpp
  mujoco_model.cpp
  renderer.cpp
  sample.cpp
  scene_generator.cpp
  stereo_kernels.cpp
  stereo_matcher.cpp
  stereo_rectification.cpp
  world.cpp
)
target_include_directories(posetriage_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_sim PUBLIC posetriage_geometry posetriage_scenes PRIVATE mujoco::mujoco ${OSMESA_LIBRARY}
  Threads::Threads)
target_include_directories(posetriage_sim PRIVATE ${OSMESA_INCLUDE_DIR})
posetriage_target_defaults(posetriage_sim)
