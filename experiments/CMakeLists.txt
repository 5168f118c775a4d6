configure_file(revision.hpp.in ${PROJECT_BINARY_DIR}/generated/experiments/revision.hpp @ONLY)

# Everything but main(), so tests can drive the command layer directly.
add_library(posetriage_experiments
  commands/register_command.cpp
  config/pose_file.cpp
  config/register_config.cpp
  config/yaml_reader.cpp
)
target_include_directories(posetriage_experiments PUBLIC ${PROJECT_SOURCE_DIR}
                           ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(posetriage_experiments
  PUBLIC posetriage_core yaml-cpp CLI11::CLI11
  PRIVATE nlohmann_json::nlohmann_json)
posetriage_target_defaults(posetriage_experiments)

add_executable(posetriage main.cpp)
target_link_libraries(posetriage PRIVATE posetriage_experiments)
set_target_properties(posetriage PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage)

if(POSETRIAGE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
