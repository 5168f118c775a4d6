include(GoogleTest)

# Shared test helpers: temporary directories, YCB location, scene construction.
add_library(posetriage_test_support STATIC support/test_support.cpp)
target_link_libraries(posetriage_test_support PUBLIC posetriage_io posetriage_metrics posetriage_registration GTest::gtest)
target_compile_definitions(posetriage_test_support PUBLIC
  POSETRIAGE_YCB_DIR="${PROJECT_SOURCE_DIR}/../shared/ycb"
  POSETRIAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
posetriage_target_defaults(posetriage_test_support)

add_executable(posetriage_core_tests
  core/geometry/depth_raster_test.cpp
  core/geometry/diameter_test.cpp
  core/geometry/kdtree_test.cpp
  core/geometry/mesh_test.cpp
  core/geometry/morton_test.cpp
  core/geometry/point_blocks_test.cpp
  core/geometry/region_crop_test.cpp
  core/geometry/point_cloud_test.cpp
  core/geometry/pose_test.cpp
  core/geometry/sampling_test.cpp
  core/io/cloud_io_test.cpp
  core/io/model_io_test.cpp
  core/io/pcd_format_test.cpp
  core/io/ply_format_test.cpp
  core/metrics/alignment_test.cpp
  core/metrics/pose_error_test.cpp
  core/metrics/visibility_test.cpp
  core/parallel_test.cpp
  core/registration/icp_pairs_test.cpp
  core/registration/icp_scene_test.cpp
  core/registration/icp_test.cpp
  core/registration/model_index_test.cpp
)
target_link_libraries(posetriage_core_tests PRIVATE posetriage_test_support GTest::gtest_main)
posetriage_target_defaults(posetriage_core_tests)
gtest_discover_tests(posetriage_core_tests DISCOVERY_TIMEOUT 60)

# The global-registration baseline (FPFH + RANSAC + ICP); its own binary, so the core tests do
# not link PCL's features.
add_executable(posetriage_global_registration_tests
  core/registration/global_registration_test.cpp
)
target_link_libraries(posetriage_global_registration_tests PRIVATE posetriage_global_registration
  posetriage_test_support GTest::gtest_main)
posetriage_target_defaults(posetriage_global_registration_tests)
gtest_discover_tests(posetriage_global_registration_tests DISCOVERY_TIMEOUT 60)

add_executable(posetriage_mitigation_tests
  core/mitigation/bo_icp_test.cpp
  core/mitigation/gaussian_process_test.cpp
  core/mitigation/robust_icp_test.cpp
)
target_link_libraries(posetriage_mitigation_tests PRIVATE posetriage_mitigation posetriage_test_support
  GTest::gtest_main)
posetriage_target_defaults(posetriage_mitigation_tests)
gtest_discover_tests(posetriage_mitigation_tests DISCOVERY_TIMEOUT 60)

add_executable(posetriage_pipeline_tests core/pipeline/features_test.cpp
  core/pipeline/scene_crop_test.cpp core/pipeline/triage_pipeline_test.cpp)
target_link_libraries(posetriage_pipeline_tests PRIVATE posetriage_pipeline posetriage_test_support GTest::gtest_main)
posetriage_target_defaults(posetriage_pipeline_tests)
gtest_discover_tests(posetriage_pipeline_tests DISCOVERY_TIMEOUT 60)

# With the learned stages (model files of every input kind behind the stage interfaces).
add_executable(posetriage_learning_tests core/learning/network_test.cpp core/learning/reconstructor_test.cpp
  core/pipeline/learned_stages_test.cpp core/mitigation/reconstruction_test.cpp)
# The model-file tests write broken archives through LibTorch itself.
target_link_libraries(posetriage_learning_tests PRIVATE posetriage_learning posetriage_pipeline_learned posetriage_reconstruction
  posetriage_test_support GTest::gtest_main ${TORCH_LIBRARIES})
posetriage_target_defaults(posetriage_learning_tests)
gtest_discover_tests(posetriage_learning_tests DISCOVERY_TIMEOUT 60)

add_executable(posetriage_sim_tests
  scenes/procedural_test.cpp
  sim/active_stereo_test.cpp
  sim/collision_parts_test.cpp
  sim/depth_sensor_test.cpp
  sim/error_case_test.cpp
  sim/mujoco_error_test.cpp
  sim/placement_test.cpp
  sim/renderer_test.cpp
  sim/sample_test.cpp
  sim/stereo_matcher_test.cpp
)
target_link_libraries(posetriage_sim_tests PRIVATE posetriage_sim posetriage_test_support
  mujoco::mujoco GTest::gtest_main)
posetriage_target_defaults(posetriage_sim_tests)
gtest_discover_tests(posetriage_sim_tests DISCOVERY_TIMEOUT 60)

add_executable(posetriage_experiments_tests
  experiments/benchmark_test.cpp
  experiments/catalog_grasp_test.cpp
  experiments/cli_test.cpp
  experiments/config/bo_icp_config_test.cpp
  experiments/config/grasp_file_test.cpp
  experiments/config/hypothesis_config_test.cpp
  experiments/config/pose_file_test.cpp
  experiments/config/procedural_config_test.cpp
  experiments/config/robot_task_test.cpp
  experiments/config/yaml_reader_test.cpp
  experiments/config/register_config_test.cpp
  experiments/dataset_test.cpp
  experiments/h5_file_test.cpp
  experiments/io/output_dir_test.cpp
  experiments/io/sha256_test.cpp
  experiments/training/curriculum_test.cpp
  experiments/learning_command_test.cpp
  experiments/refine_command_test.cpp
  experiments/run_command_test.cpp
  experiments/mitigations_test.cpp
)
target_link_libraries(posetriage_experiments_tests PRIVATE posetriage_experiments
  posetriage_test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(posetriage_experiments_tests PRIVATE
  POSETRIAGE_BINARY="$<TARGET_FILE:posetriage>")
add_dependencies(posetriage_experiments_tests posetriage)
posetriage_target_defaults(posetriage_experiments_tests)
gtest_discover_tests(posetriage_experiments_tests DISCOVERY_TIMEOUT 60)

# Bar charts: the plot sources and the PNG writer compiled in directly (they need only libpng and
# cairo), so the chart tests build in seconds instead of after the LibTorch-backed libraries.
add_executable(posetriage_plot_tests experiments/plot_test.cpp experiments/figures_test.cpp
  ${PROJECT_SOURCE_DIR}/experiments/io/figures.cpp
  ${PROJECT_SOURCE_DIR}/experiments/io/plot.cpp
  ${PROJECT_SOURCE_DIR}/experiments/io/plot_layout.cpp
  ${PROJECT_SOURCE_DIR}/experiments/io/plot_surface.cpp
  ${PROJECT_SOURCE_DIR}/experiments/io/plot_text.cpp
  ${PROJECT_SOURCE_DIR}/experiments/io/png_writer.cpp)
target_link_libraries(posetriage_plot_tests PRIVATE posetriage_test_support PNG::PNG
  PkgConfig::CAIRO GTest::gtest_main)
posetriage_target_defaults(posetriage_plot_tests)
gtest_discover_tests(posetriage_plot_tests DISCOVERY_TIMEOUT 60)

add_executable(posetriage_robot_tests
  robot/external_arm_test.cpp
  robot/panda_kinematics_test.cpp
  robot/grasp_test.cpp
  robot/grasp_validation_test.cpp
  robot/panda_mjcf_test.cpp
  robot/sim_frame_test.cpp
)
target_link_libraries(posetriage_robot_tests PRIVATE posetriage_robot_mujoco posetriage_sim posetriage_test_support mujoco::mujoco
  GTest::gtest_main)
posetriage_target_defaults(posetriage_robot_tests)
gtest_discover_tests(posetriage_robot_tests DISCOVERY_TIMEOUT 60)

add_executable(posetriage_remote_tests robot/remote_test.cpp robot/remote_fault_test.cpp)
target_link_libraries(posetriage_remote_tests PRIVATE posetriage_robot_remote posetriage_robot_mujoco posetriage_test_support cppzmq
  GTest::gtest_main)
posetriage_target_defaults(posetriage_remote_tests)
gtest_discover_tests(posetriage_remote_tests DISCOVERY_TIMEOUT 60)

# robot.safety / robot.remote against their hard bounds: the robot section's reader compiled in
# directly, so these build without the LibTorch-backed experiments library (and under sanitizers).
add_executable(posetriage_robot_config_tests experiments/config/robot_limits_test.cpp
  ${PROJECT_SOURCE_DIR}/experiments/config/robot_config.cpp ${PROJECT_SOURCE_DIR}/experiments/config/pose_file.cpp
  ${PROJECT_SOURCE_DIR}/experiments/config/yaml_reader.cpp)
target_link_libraries(posetriage_robot_config_tests PRIVATE posetriage_robot_remote yaml-cpp GTest::gtest_main)
posetriage_target_defaults(posetriage_robot_config_tests)
gtest_discover_tests(posetriage_robot_config_tests DISCOVERY_TIMEOUT 60)

# Next-best-view: the planners and the mitigation on synthetic scenes (core), its config section
# with the mitigation and training configs (experiments), and on simulated occlusion scenes with the arm's
# wrist camera (robot).
add_executable(posetriage_nbv_tests
  core/mitigation/view_field_test.cpp
  experiments/config/mitigation_config_test.cpp
  experiments/config/nbv_config_test.cpp
  experiments/config/train_config_test.cpp
  robot/next_best_view_test.cpp
)
target_link_libraries(posetriage_nbv_tests PRIVATE posetriage_mitigation posetriage_robot_mujoco posetriage_sim
  posetriage_experiments posetriage_test_support mujoco::mujoco GTest::gtest_main)
posetriage_target_defaults(posetriage_nbv_tests)
gtest_discover_tests(posetriage_nbv_tests DISCOVERY_TIMEOUT 60)
