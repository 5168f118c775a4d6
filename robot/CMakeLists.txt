# The robot layer, one library and namespace per folder: kinematics/ (robot::kinematics) <- the
# Robot interface and the grasp planner (robot) <- mujoco/, the simulated arm (robot::mujoco)
# <- remote/ (robot::remote).
add_library(posetriage_robot_kinematics
  kinematics/panda.cpp
)
target_include_directories(posetriage_robot_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_robot_kinematics PUBLIC posetriage_geometry)
posetriage_target_defaults(posetriage_robot_kinematics)

add_library(posetriage_robot
  interfaces.cpp
  grasp.cpp
  antipodal_grasps.cpp
  view_source.cpp
)
target_include_directories(posetriage_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_robot PUBLIC posetriage_robot_kinematics posetriage_sim posetriage_scenes
  posetriage_mitigation posetriage_geometry)
posetriage_target_defaults(posetriage_robot)

# The simulated arm and the MuJoCo backend; MuJoCo stays behind these sources.
add_library(posetriage_robot_mujoco
  mujoco/panda_mjcf.cpp
  mujoco/mujoco_kinematics.cpp
  mujoco/sim_backend.cpp
  mujoco/sim_robot.cpp
  mujoco/grasp_validation.cpp
)
target_include_directories(posetriage_robot_mujoco PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(posetriage_robot_mujoco PUBLIC posetriage_robot PRIVATE mujoco::mujoco)
posetriage_target_defaults(posetriage_robot_mujoco)

# The remote backend and the robot server: protobuf messages over ZeroMQ (robot/PROTOCOL.md).
# Only this library and its tests see protobuf and ZeroMQ headers.
# Generated as <build>/generated/proto/robot/remote/robot.pb.{h,cc}, included as "robot/remote/robot.pb.h".
set(ROBOT_PROTO_OUT ${PROJECT_BINARY_DIR}/generated/proto)
set(ROBOT_PROTO_GEN ${ROBOT_PROTO_OUT}/robot/remote/robot.pb.cc ${ROBOT_PROTO_OUT}/robot/remote/robot.pb.h)
add_custom_command(
  OUTPUT ${ROBOT_PROTO_GEN}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ROBOT_PROTO_OUT}
  COMMAND protobuf::protoc --cpp_out ${ROBOT_PROTO_OUT} -I ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/remote/robot.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/remote/robot.proto protobuf::protoc
  COMMENT "protoc robot/remote/robot.proto"
  VERBATIM)
add_library(posetriage_robot_remote
  ${ROBOT_PROTO_GEN}
  remote/remote_robot.cpp
  remote/replies.cpp
  remote/robot_server.cpp
  remote/wire.cpp
)
target_include_directories(posetriage_robot_remote PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(posetriage_robot_remote SYSTEM PUBLIC ${ROBOT_PROTO_OUT})
target_link_libraries(posetriage_robot_remote PUBLIC posetriage_robot protobuf::libprotobuf PRIVATE cppzmq)
posetriage_target_defaults(posetriage_robot_remote)
