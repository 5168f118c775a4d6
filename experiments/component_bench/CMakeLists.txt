# Component benchmarks: each program measures one part (ICP, rendering, datasets, the robot,
# grasps, BO-ICP, next-best-view) on its own. Built with the project, run by hand, never as tests.
add_executable(posetriage_icp_bench icp_bench.cpp)
target_link_libraries(posetriage_icp_bench PRIVATE posetriage_io posetriage_metrics posetriage_registration posetriage_pcl benchmark::benchmark)
set_target_properties(posetriage_icp_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_icp_bench)
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as instantiated by PCL's ICP.
set_source_files_properties(icp_bench.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)

add_executable(posetriage_render_bench render_bench.cpp)
target_link_libraries(posetriage_render_bench PRIVATE posetriage_sim benchmark::benchmark)
set_target_properties(posetriage_render_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_render_bench)

add_executable(posetriage_dataset_bench dataset_bench.cpp)
target_link_libraries(posetriage_dataset_bench PRIVATE posetriage_experiments)
set_target_properties(posetriage_dataset_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_dataset_bench)

add_executable(posetriage_robot_bench robot_bench.cpp)
target_link_libraries(posetriage_robot_bench PRIVATE posetriage_experiments)
target_compile_definitions(posetriage_robot_bench PRIVATE POSETRIAGE_BINARY="$<TARGET_FILE:posetriage>")
add_dependencies(posetriage_robot_bench posetriage)
set_target_properties(posetriage_robot_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_robot_bench)

# BO-ICP on the bad_init samples of a generated dataset: ADD-S success before / after, ICP runs, time.
add_executable(posetriage_bo_icp_bench bo_icp_bench.cpp)
target_link_libraries(posetriage_bo_icp_bench PRIVATE posetriage_experiments)
set_target_properties(posetriage_bo_icp_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_bo_icp_bench)

# Next-best-view on simulated occlusion scenes: ADD-S, visible fraction, views and time before and
# after the mitigation, field against discrete planner.
add_executable(posetriage_nbv_bench nbv_bench.cpp)
target_link_libraries(posetriage_nbv_bench PRIVATE posetriage_experiments)
set_target_properties(posetriage_nbv_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_nbv_bench)

# Ground-truth grasp success per catalog object with the config's arm and hand.
add_executable(posetriage_grasp_bench grasp_bench.cpp)
target_link_libraries(posetriage_grasp_bench PRIVATE posetriage_experiments)
set_target_properties(posetriage_grasp_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
posetriage_target_defaults(posetriage_grasp_bench)
