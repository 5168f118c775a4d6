# The built-in object catalog is compiled in, so the binary needs no data files.
file(READ ${PROJECT_SOURCE_DIR}/scenes/objects.yaml POSETRIAGE_CATALOG_TEXT)
configure_file(config/builtin_catalog.cpp.in ${PROJECT_BINARY_DIR}/generated/experiments/builtin_catalog.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/objects.yaml)

# Everything but main(), so tests can drive the command layer directly.
add_library(posetriage_experiments
  ${PROJECT_BINARY_DIR}/generated/experiments/builtin_catalog.cpp
  benchmark/benchmark.cpp
  benchmark/benchmark_report.cpp
  benchmark/energy.cpp
  benchmark/loop.cpp
  bop/bop_dataset.cpp
  bop/bop_metrics.cpp
  commands/backend.cpp
  commands/benchmark_command.cpp
  commands/generate_command.cpp
  commands/icp_baseline_command.cpp
  commands/learning_command.cpp
  commands/mitigate_command.cpp
  commands/mitigations.cpp
  commands/reconstructor_command.cpp
  commands/refine_command.cpp
  commands/preview_command.cpp
  commands/register_command.cpp
  commands/render_command.cpp
  commands/robot_server_command.cpp
  commands/run_command.cpp
  dataset/bop_writer.cpp
  dataset/dataset_check.cpp
  dataset/dataset_config.cpp
  dataset/dataset_readme.cpp
  dataset/dataset_layout.cpp
  dataset/generator.cpp
  dataset/h5_file.cpp
  dataset/progress.cpp
  dataset/sample_table.cpp
  learning/curriculum.cpp
  learning/learning_data.cpp
  learning/reconstruction_data.cpp
  learning/split.cpp
  learning/report.cpp
  learning/train_config.cpp
  io/output_dir.cpp
  io/plot.cpp
  io/plot_layout.cpp
  io/plot_text.cpp
  io/png_reader.cpp
  io/png_writer.cpp
  io/sha256.cpp
  config/benchmark_config.cpp
  config/bo_icp_config.cpp
  config/nbv_config.cpp
  config/pose_file.cpp
  config/mitigation_config.cpp
  config/register_config.cpp
  config/render_config.cpp
  config/robot_config.cpp
  config/yaml_reader.cpp
)
add_dependencies(posetriage_experiments posetriage_revision)
target_include_directories(posetriage_experiments PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments
  PUBLIC posetriage_core posetriage_sim posetriage_scenes posetriage_robot posetriage_robot_remote posetriage_learning posetriage_mitigation posetriage_reconstruction posetriage_pipeline posetriage_pipeline_learned posetriage_global_registration yaml-cpp CLI11::CLI11
  PRIVATE nlohmann_json::nlohmann_json PNG::PNG PkgConfig::CAIRO posetriage_hdf5)
posetriage_target_defaults(posetriage_experiments)

add_executable(posetriage main.cpp)
target_link_libraries(posetriage PRIVATE posetriage_experiments)
set_target_properties(posetriage PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage)

if(POSETRIAGE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
