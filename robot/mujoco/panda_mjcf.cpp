#include "robot/mujoco/panda_mjcf.hpp"

#include <sstream>

#include "scenes/scene_spec.hpp"

namespace posetriage::robot::mujoco {

namespace {

std::string vec(const Eigen::VectorXd& v) { return scenes::mjcf_numbers(v); }
std::string quat(const Eigen::Matrix3d& R) { return scenes::mjcf_quat(R); }

// Arm geoms touch the world (table, objects: contype 1) but not each other.
constexpr const char* kArmContacts = " contype=\"2\" conaffinity=\"1\"";

// The fixed part of modified-DH link i in its parent's frame: RotX(alpha) Trans(a, 0, d) (the
// translation along z commutes with the joint's turn about z).
Eigen::Isometry3d link_offset(int i) {
  const auto& dh = kinematics::PandaKinematics::kDh[static_cast<std::size_t>(i)];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(dh[2], Eigen::Vector3d::UnitX()));
  T.translate(Eigen::Vector3d(dh[0], 0.0, dh[1]));
  return T;
}

}  // namespace

std::string panda_joint_name(int joint) { return "panda_joint" + std::to_string(joint + 1); }

PandaMjcf panda_mjcf(const PandaMount& mount, const kinematics::PandaKinematics& kinematics) {
  std::ostringstream b, a;
  const std::string link_rgba = "0.92 0.92 0.95 1";
  b << "    <body name=\"panda_base\" pos=\"" << vec(mount.T_world_base.translation())
    << "\" quat=\"" << quat(mount.T_world_base.linear()) << "\">\n"
    << "      <geom type=\"cylinder\" size=\"0.06 0.05\" pos=\"0 0 0.05\" rgba=\"" << link_rgba
    << "\"/>\n";
  // Joints 1-7, each body nested in the previous one.
  std::string indent = "      ";
  for (int i = 0; i < 7; ++i) {
    const Eigen::Isometry3d T = link_offset(i);
    b << indent << "<body name=\"panda_link" << i + 1 << "\" pos=\"" << vec(T.translation())
      << "\" quat=\"" << quat(T.linear()) << "\">\n";
    indent += "  ";
    b << indent << "<inertial pos=\"0 0 0\" mass=\"" << (i < 4 ? 2.5 : 1.2)
      << "\" diaginertia=\"0.01 0.01 0.01\"/>\n";
    b << indent << "<joint name=\"" << panda_joint_name(i)
      << "\" type=\"hinge\" axis=\"0 0 1\" range=\""
      << kinematics::PandaKinematics::kLower[static_cast<std::size_t>(i)] << " "
      << kinematics::PandaKinematics::kUpper[static_cast<std::size_t>(i)]
      << "\" limited=\"true\" damping=\"" << (i < 4 ? 80 : 30) << "\" armature=\"0.1\"/>\n";
    // A capsule from this joint to the next joint (or the flange).
    const Eigen::Vector3d next = i < 6
                                     ? link_offset(i + 1).translation()
                                     : Eigen::Vector3d(0, 0, kinematics::PandaKinematics::kFlange);
    if (next.norm() > 1e-6) {
      b << indent << "<geom type=\"capsule\" fromto=\"0 0 0 " << vec(next) << "\" size=\""
        << (i < 4 ? 0.055 : 0.045) << "\" rgba=\"" << link_rgba << "\"" << kArmContacts << "/>\n";
    }
  }
  // The hand on the flange, turned -45 deg; fingers slide along its y axis.
  Eigen::Isometry3d hand = Eigen::Isometry3d::Identity();
  hand.translate(Eigen::Vector3d(0, 0, kinematics::PandaKinematics::kFlange));
  hand.rotate(Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ()));
  const double finger_length = 0.05, palm = kinematics.tcp_offset - finger_length + 0.01;
  b << indent << "<body name=\"panda_hand\" pos=\"" << vec(hand.translation()) << "\" quat=\""
    << quat(hand.linear()) << "\">\n";
  const std::string h = indent + "  ";
  b << h << "<inertial pos=\"0 0 0.04\" mass=\"0.7\" diaginertia=\"0.002 0.002 0.002\"/>\n"
    << h << "<geom name=\"panda_palm\" type=\"box\" size=\"0.025 0.1 " << palm / 2
    << "\" pos=\"0 0 " << palm / 2 << "\" rgba=\"0.2 0.2 0.2 1\"" << kArmContacts << "/>\n"
    << h << "<site name=\"" << kPandaTcpSite << "\" pos=\"0 0 " << kinematics.tcp_offset
    << "\" size=\"0.005\"/>\n";
  // Eye-in-hand camera on the palm's side, looking along the approach (the hand's z), image x along
  // the hand's x.
  b << h << "<camera name=\"" << kPandaWristCamera
    << "\" pos=\"0.06 0 0.02\" xyaxes=\"1 0 0 0 -1 0\" fovy=\"" << mount.wrist_camera_fovy
    << "\"/>\n";
  // Finger damping 100 N s/m: the 35 N a finger gets at most moves it at 0.35 m/s, 0.7 mm per
  // 2 ms step, so a pad cannot step through a can's 4 mm wall (at 10 N s/m it did).
  // The pads' priority makes their stiff contact parameters those of every pad contact. Mixed
  // with an object's default (softer) ones, a light object squeezed by 20 N let the pads sink
  // 5-10 mm into it, the contact normal turned towards the pad's centre and the object was
  // pushed out of the jaws (the 18 g strawberry: empty gripper in every trial).
  for (const auto& [name, side] :
       {std::pair{kPandaLeftFinger, 1.0}, std::pair{kPandaRightFinger, -1.0}}) {
    b << h << "<body name=\"" << name << "\" pos=\"0 0 " << palm << "\">\n"
      << h << "  <inertial pos=\"0 0 0.02\" mass=\"0.05\" diaginertia=\"1e-5 1e-5 1e-5\"/>\n"
      << h << "  <joint name=\"" << name << "_joint\" type=\"slide\" axis=\"0 " << side
      << " 0\" range=\"0 " << mount.max_opening / 2
      << "\" limited=\"true\" solreflimit=\"0.004 1\" damping=\"100\"/>\n"
      << h << "  <geom name=\"" << name << "_pad\" type=\"box\" size=\"0.01 0.006 "
      << finger_length / 2 << "\" pos=\"0 " << side * 0.006 << " " << finger_length / 2
      << "\" friction=\"" << mount.finger_friction
      << " 0.01 0.0001\" rgba=\"0.1 0.1 0.1 1\" condim=\"4\" priority=\"1\" solref=\"0.004 1\" "
         "solimp=\"0.95 0.99 "
         "0.001\""
      << kArmContacts << "/>\n"
      << h << "</body>\n";
  }
  b << indent << "</body>\n";
  for (int i = 7; i >= 0; --i) {
    indent.resize(indent.size() - 2);
    b << indent << "</body>\n";
  }
  // Position servos on the joints, force on the fingers (positive closes).
  for (int i = 0; i < 7; ++i) {
    a << "    <position name=\"" << panda_joint_name(i) << "_servo\" joint=\""
      << panda_joint_name(i) << "\" kp=\"" << (i < 4 ? 3000 : 1000) << "\" ctrlrange=\""
      << kinematics::PandaKinematics::kLower[static_cast<std::size_t>(i)] << " "
      << kinematics::PandaKinematics::kUpper[static_cast<std::size_t>(i)]
      << "\" ctrllimited=\"true\"/>\n";
  }
  for (const char* name : {kPandaLeftFinger, kPandaRightFinger}) {
    a << "    <motor name=\"" << name << "_force\" joint=\"" << name
      << "_joint\" gear=\"-1\" ctrlrange=\"-" << kPandaMaxGripForce / 2 << " "
      << kPandaMaxGripForce / 2 << "\" ctrllimited=\"true\"/>\n";
  }
  return {b.str(), a.str()};
}

std::string panda_mjcf_document(const PandaMount& mount) {
  const PandaMjcf arm = panda_mjcf(mount, kinematics::PandaKinematics{});
  return "<mujoco model=\"posetriage_panda\">\n  <worldbody>\n" + arm.bodies +
         "  </worldbody>\n  <actuator>\n" + arm.actuators + "  </actuator>\n</mujoco>\n";
}

}  // namespace posetriage::robot::mujoco
