# libFuzzer targets (POSETRIAGE_FUZZ=ON, clang; scripts/fuzz.sh TARGET SECONDS builds and runs
# one with its seed corpus, corpus/TARGET). Each reads any bytes through one boundary of the
# project and must end in a typed error or a valid result, never a crash or a sanitizer report.

function(posetriage_fuzz_target name source)
  add_executable(${name} ${source} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  posetriage_target_defaults(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

set(CONFIG_DIR ${PROJECT_SOURCE_DIR}/experiments/config)

# The robot protocol, both sides, over an in-memory robot (tests/robot/fake_robot.hpp).
posetriage_fuzz_target(fuzz_robot_server robot_server_fuzz.cpp)
target_link_libraries(fuzz_robot_server PRIVATE posetriage_robot_remote)
posetriage_fuzz_target(fuzz_robot_client robot_client_fuzz.cpp)
target_link_libraries(fuzz_robot_client PRIVATE posetriage_robot_remote)

# The config readers, compiled in directly (no LibTorch-backed experiments library).
posetriage_fuzz_target(fuzz_pose_file pose_file_fuzz.cpp ${CONFIG_DIR}/pose_file.cpp ${CONFIG_DIR}/yaml_reader.cpp)
target_link_libraries(fuzz_pose_file PRIVATE posetriage_geometry yaml-cpp)
posetriage_fuzz_target(fuzz_config config_fuzz.cpp ${CONFIG_DIR}/yaml_reader.cpp ${CONFIG_DIR}/pose_file.cpp
  ${CONFIG_DIR}/register_config.cpp ${CONFIG_DIR}/render_config.cpp ${CONFIG_DIR}/robot_config.cpp
  ${CONFIG_DIR}/grasp_file.cpp ${PROJECT_BINARY_DIR}/generated/experiments/builtin_catalog.cpp)
target_link_libraries(fuzz_config PRIVATE posetriage_robot_remote posetriage_robot_mujoco posetriage_sim posetriage_scenes yaml-cpp)
posetriage_fuzz_target(fuzz_catalog catalog_fuzz.cpp ${CONFIG_DIR}/yaml_reader.cpp ${CONFIG_DIR}/render_config.cpp
  ${CONFIG_DIR}/grasp_file.cpp ${PROJECT_BINARY_DIR}/generated/experiments/builtin_catalog.cpp)
target_link_libraries(fuzz_catalog PRIVATE posetriage_sim posetriage_scenes yaml-cpp)

# Point clouds and meshes through the public file-based readers.
posetriage_fuzz_target(fuzz_point_cloud point_cloud_fuzz.cpp)
target_link_libraries(fuzz_point_cloud PRIVATE posetriage_io)
posetriage_fuzz_target(fuzz_mesh mesh_fuzz.cpp)
target_link_libraries(fuzz_mesh PRIVATE posetriage_io)
posetriage_fuzz_target(fuzz_model_points model_points_fuzz.cpp)
target_link_libraries(fuzz_model_points PRIVATE posetriage_io)
