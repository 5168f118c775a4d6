#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "scenes/object_spec.hpp"

namespace posetriage::scenes {

/// An object placed in the world. Object ids label segmentation and point clouds: 0 is the
/// background (table), the target is 1, other objects count up from 2.
struct PlacedObject {
  ObjectSpec object;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  int id = 1;
};

/// A static box that hides part of the view; it has no contacts.
struct Occluder {
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);  ///< m, edge lengths
  Eigen::Isometry3d T_world_occluder = Eigen::Isometry3d::Identity();
  Eigen::Vector4d rgba = Eigen::Vector4d(0.4, 0.4, 0.45, 1.0);
  int id = 100;
};

/// The depth camera (and the projector of a stereo sensor, `baseline` to its right).
struct CameraSpec {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< OpenCV convention
  double fovy = 45.0;      ///< degrees, vertical field of view
  int width = 640;         ///< pixels
  int height = 480;        ///< pixels
  double baseline = 0.05;  ///< m, camera-to-projector distance along the camera's x
  // The infrared pair of an active-stereo sensor: left IR camera at the depth camera, right IR
  // camera `ir_baseline` to its right, the dot projector half-way.
  int ir_width = 640;           ///< pixels
  int ir_height = 360;          ///< pixels
  double ir_focal = 460.0;      ///< px, square pixels
  double ir_baseline = 0.0545;  ///< m
};

/// Everything a scene holds; the first object is the target.
struct SceneSpec {
  std::string name = "scene";
  Eigen::Vector3d table_size = Eigen::Vector3d(0.8, 0.6, 0.04);  ///< m; its top is at z = 0
  std::vector<PlacedObject> objects;
  std::vector<Occluder> occluders;
  CameraSpec camera;
  /// MJCF added by higher layers (the robot's arm): elements for <worldbody> and <actuator>,
  /// elements directly under <mujoco> (e.g. an <include>), and the files they refer to (name in
  /// the document -> path on disk).
  std::string extra_bodies;
  std::string extra_actuators;
  std::string extra_top;
  std::map<std::string, std::string> extra_files;
};

/// An MJCF document with the files it refers to (name in the document -> path on disk).
struct SceneMjcf {
  std::string xml;
  std::map<std::string, std::string> files;
};

/// Geom groups of the generated MJCF: what the renderer shows and what it can hide.
inline constexpr int kVisualGroup = 0;     ///< table and object surfaces
inline constexpr int kOccluderGroup = 2;   ///< occluders (hidden to measure visible fractions)
inline constexpr int kCollisionGroup = 3;  ///< mesh objects' convex collision parts (never drawn)

/// Names used in the MJCF for objects, occluders and cameras.
std::string body_name(int object_id);
std::string occluder_name(int occluder_id);
inline constexpr const char* kCameraName = "camera";
inline constexpr const char* kProjectorName = "projector";
inline constexpr const char* kIrLeftName = "ir_left";
inline constexpr const char* kIrRightName = "ir_right";
inline constexpr const char* kIrProjectorName = "ir_projector";

/// MJCF attribute text: numbers separated by spaces (9 significant digits), and a rotation as
/// MuJoCo's quaternion (w x y z).
std::string mjcf_numbers(const Eigen::VectorXd& v);
std::string mjcf_quat(const Eigen::Matrix3d& R);

/// The scene as MJCF: a static table, one free body per object (primitives as one geom, meshes
/// as a visual and a collision geom), static occluders, a light, the camera and the projector.
SceneMjcf build_mjcf(const SceneSpec& spec);

}  // namespace posetriage::scenes
