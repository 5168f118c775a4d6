# The built-in object catalog is compiled in, so the binary needs no data files.
file(READ ${PROJECT_SOURCE_DIR}/scenes/objects.yaml POSETRIAGE_CATALOG_TEXT)
configure_file(config/builtin_catalog.cpp.in ${PROJECT_BINARY_DIR}/generated/experiments/builtin_catalog.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/objects.yaml)

# One library and namespace (posetriage::experiments::<folder>) per folder, each depending only on
# those before it:
#   io <- config <- loop <- dataset <- training, bop;  loop <- benchmark;  all <- commands.

# The program's files and displays: PNG, plots, digests, output folders, progress.
add_library(posetriage_experiments_io
  io/figures.cpp
  io/output_dir.cpp
  io/plot.cpp
  io/plot_layout.cpp
  io/plot_surface.cpp
  io/plot_text.cpp
  io/png_reader.cpp
  io/png_writer.cpp
  io/progress.cpp
  io/sha256.cpp
)
target_include_directories(posetriage_experiments_io PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_io PUBLIC posetriage_io PRIVATE nlohmann_json::nlohmann_json PNG::PNG OpenSSL::Crypto PkgConfig::CAIRO)
add_dependencies(posetriage_experiments_io posetriage_revision)
posetriage_target_defaults(posetriage_experiments_io)

# Every YAML config and its validation, and the object catalog.
add_library(posetriage_experiments_config
  ${PROJECT_BINARY_DIR}/generated/experiments/builtin_catalog.cpp
  config/benchmark_config.cpp
  config/bo_icp_config.cpp
  config/grasp_file.cpp
  config/mitigation_config.cpp
  config/nbv_config.cpp
  config/pose_file.cpp
  config/register_config.cpp
  config/render_config.cpp
  config/robot_config.cpp
  config/scene_config.cpp
  config/train_config.cpp
  config/yaml_reader.cpp
)
target_include_directories(posetriage_experiments_config PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_config PUBLIC posetriage_experiments_io posetriage_sim posetriage_scenes posetriage_robot_mujoco posetriage_robot_remote posetriage_learning posetriage_mitigation posetriage_pipeline posetriage_global_registration yaml-cpp)
add_dependencies(posetriage_experiments_config posetriage_revision)
posetriage_target_defaults(posetriage_experiments_config)

# The wiring of the loop: robot, task, capture, object models, mitigation registry, methods.
add_library(posetriage_experiments_loop
  loop/methods.cpp
  loop/mitigations.cpp
  loop/object_models.cpp
  loop/pick.cpp
  loop/robot_setup.cpp
)
target_include_directories(posetriage_experiments_loop PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_loop PUBLIC posetriage_experiments_config posetriage_pipeline_learned posetriage_reconstruction)
add_dependencies(posetriage_experiments_loop posetriage_revision)
posetriage_target_defaults(posetriage_experiments_loop)

# Dataset generation, layout, HDF5 and BOP writing, checking.
add_library(posetriage_experiments_dataset
  dataset/bop_writer.cpp
  dataset/dataset_check.cpp
  dataset/dataset_folder.cpp
  dataset/dataset_layout.cpp
  dataset/dataset_readme.cpp
  dataset/generator.cpp
  dataset/h5_file.cpp
  dataset/sample_table.cpp
  dataset/worker_pool.cpp
)
target_include_directories(posetriage_experiments_dataset PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_dataset PUBLIC posetriage_experiments_loop PRIVATE nlohmann_json::nlohmann_json PNG::PNG posetriage_hdf5)
add_dependencies(posetriage_experiments_dataset posetriage_revision)
posetriage_target_defaults(posetriage_experiments_dataset)

# Training data, splits, curricula and reports of the learned stages (the networks are core/learning).
add_library(posetriage_experiments_training
  training/curriculum.cpp
  training/learning_data.cpp
  training/reconstruction_data.cpp
  training/report.cpp
  training/split.cpp
)
target_include_directories(posetriage_experiments_training PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_training PUBLIC posetriage_experiments_dataset PRIVATE nlohmann_json::nlohmann_json posetriage_hdf5)
add_dependencies(posetriage_experiments_training posetriage_revision)
posetriage_target_defaults(posetriage_experiments_training)

# Recorded frames in the BOP layout and the BOP metrics.
add_library(posetriage_experiments_bop
  bop/bop_dataset.cpp
  bop/bop_metrics.cpp
)
target_include_directories(posetriage_experiments_bop PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_bop PUBLIC posetriage_experiments_dataset PRIVATE nlohmann_json::nlohmann_json PNG::PNG)
add_dependencies(posetriage_experiments_bop posetriage_revision)
posetriage_target_defaults(posetriage_experiments_bop)

# The closed-loop benchmark and its report.
add_library(posetriage_experiments_benchmark
  benchmark/benchmark.cpp
  benchmark/benchmark_report.cpp
  benchmark/energy.cpp
)
target_include_directories(posetriage_experiments_benchmark PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_benchmark PUBLIC posetriage_experiments_loop nlohmann_json::nlohmann_json)
add_dependencies(posetriage_experiments_benchmark posetriage_revision)
posetriage_target_defaults(posetriage_experiments_benchmark)

# The subcommands of the posetriage program.
add_library(posetriage_experiments_commands
  commands/benchmark_command.cpp
  commands/generate_command.cpp
  commands/grasps_command.cpp
  commands/icp_baseline_command.cpp
  commands/learning_command.cpp
  commands/mitigate_command.cpp
  commands/preview_command.cpp
  commands/reconstructor_command.cpp
  commands/refine_command.cpp
  commands/register_command.cpp
  commands/render_command.cpp
  commands/robot_server_command.cpp
  commands/run_command.cpp
)
target_include_directories(posetriage_experiments_commands PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments_commands PUBLIC posetriage_experiments_benchmark posetriage_experiments_bop posetriage_experiments_training CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json posetriage_hdf5)
add_dependencies(posetriage_experiments_commands posetriage_revision)
posetriage_target_defaults(posetriage_experiments_commands)

# Everything but main(), so tests and benches can drive the command layer directly.
add_library(posetriage_experiments INTERFACE)
target_link_libraries(posetriage_experiments INTERFACE posetriage_experiments_commands)

add_executable(posetriage main.cpp)
target_link_libraries(posetriage PRIVATE posetriage_experiments)
set_target_properties(posetriage PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage)

if(POSETRIAGE_BUILD_BENCHMARKS)
  add_subdirectory(component_bench)
endif()
