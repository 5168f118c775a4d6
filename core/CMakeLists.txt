# One library per folder, namespace posetriage::core::<folder>; each depends only on those above it:
#   core (errors, error cases) <- geometry <- io, metrics, registration;  core <- learning;
#   metrics, registration <- mitigation <- pipeline.

# The program's error types, the error cases and the fork-join of the estimate's hot sections
# (namespace posetriage::core).
find_package(Threads REQUIRED)
add_library(posetriage_core
  error_case.cpp
  parallel.cpp
)
target_include_directories(posetriage_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_core PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
posetriage_target_defaults(posetriage_core)

# Clouds, meshes, poses, cameras, sampling, spatial indices (nanoflann stays behind kdtree.cpp).
add_library(posetriage_geometry
  geometry/camera.cpp
  geometry/depth_raster.cpp
  geometry/diameter.cpp
  geometry/kdtree.cpp
  geometry/mesh.cpp
  geometry/morton.cpp
  geometry/point_blocks.cpp
  geometry/point_cloud.cpp
  geometry/pose.cpp
  geometry/region_crop.cpp
  geometry/sampling.cpp
)
target_include_directories(posetriage_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_geometry PUBLIC posetriage_core PRIVATE nanoflann::nanoflann)
posetriage_target_defaults(posetriage_geometry)

# Cloud, mesh and model files: our PLY, OBJ and PCD readers, assimp for other mesh formats.
add_library(posetriage_io
  io/cloud_io.cpp
  io/mesh_io.cpp
  io/model_io.cpp
  io/obj_format.cpp
  io/pcd_format.cpp
  io/ply_format.cpp
)
target_include_directories(posetriage_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_io PUBLIC posetriage_geometry PRIVATE assimp::assimp posetriage_pcl)
posetriage_target_defaults(posetriage_io)

# The paper's alignment metrics and the pose-error metrics.
add_library(posetriage_metrics
  metrics/alignment.cpp
  metrics/pose_error.cpp
  metrics/visibility.cpp
)
target_include_directories(posetriage_metrics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_metrics PUBLIC posetriage_geometry)
posetriage_target_defaults(posetriage_metrics)

# The point-to-point ICP and the per-object model index it searches.
add_library(posetriage_registration
  registration/icp.cpp
  registration/icp_pairs.cpp
  registration/icp_scene.cpp
  registration/model_index.cpp
)
target_include_directories(posetriage_registration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_registration PUBLIC posetriage_geometry)
posetriage_target_defaults(posetriage_registration)

# The classical global-registration baseline (FPFH + RANSAC, refined by our ICP); PCL stays
# behind its .cpp.
add_library(posetriage_global_registration
  registration/global_registration.cpp
)
target_include_directories(posetriage_global_registration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_global_registration PUBLIC posetriage_registration PRIVATE posetriage_pcl)
posetriage_target_defaults(posetriage_global_registration)
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as instantiated by PCL's features.
set_source_files_properties(registration/global_registration.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)

# Learned models (LibTorch, CPU). Only network.cpp and trainer.cpp include LibTorch.
add_library(posetriage_learning
  learning/layers.cpp
  learning/network.cpp
  learning/reconstructor.cpp
  learning/trainer.cpp
)
target_include_directories(posetriage_learning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_learning PUBLIC posetriage_core
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
posetriage_target_defaults(posetriage_learning)

# Mitigations without learned parts (BO-ICP, next-best-view) and the interface they share.
add_library(posetriage_mitigation
  mitigation/bo_icp.cpp
  mitigation/gaussian_process.cpp
  mitigation/mitigation.cpp
  mitigation/next_best_view.cpp
  mitigation/robust_icp.cpp
  mitigation/view_field.cpp
)
target_include_directories(posetriage_mitigation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_mitigation PUBLIC posetriage_metrics posetriage_registration PRIVATE posetriage_nlopt)
posetriage_target_defaults(posetriage_mitigation)

# The learned mitigation (reconstruction); LibTorch stays behind posetriage_learning.
add_library(posetriage_reconstruction
  mitigation/reconstruction.cpp
)
target_include_directories(posetriage_reconstruction PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_reconstruction PUBLIC posetriage_mitigation posetriage_learning)
posetriage_target_defaults(posetriage_reconstruction)

# The triage loop: the features the learned stages see, the stage interfaces, the pipeline.
add_library(posetriage_pipeline
  pipeline/features.cpp
  pipeline/scene_crop.cpp
  pipeline/triage_pipeline.cpp
)
target_include_directories(posetriage_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_pipeline PUBLIC posetriage_metrics posetriage_registration posetriage_mitigation)
posetriage_target_defaults(posetriage_pipeline)

# The shipped detector and attributor behind the stage interfaces.
add_library(posetriage_pipeline_learned
  pipeline/learned_stages.cpp
)
target_include_directories(posetriage_pipeline_learned PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_pipeline_learned PUBLIC posetriage_pipeline posetriage_learning)
posetriage_target_defaults(posetriage_pipeline_learned)
