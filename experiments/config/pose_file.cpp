#include "experiments/config/pose_file.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "core/geometry/pose.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

// Orthonormality tolerated in typed-in matrices (max abs deviation of R^T R from I).
constexpr double kRotationTolerance = 1e-4;
// A quaternion whose norm is this close to 1 is renormalised; farther off is an error.
constexpr double kQuaternionNormTolerance = 1e-3;

std::vector<double> read_numbers(YamlReader& r, const std::string& key, std::size_t count) {
  const YAML::Node node = r.take(key);
  if (!node.IsSequence() || node.size() != count) {
    r.fail(key, "must be a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> values;
  for (const auto& item : node) {
    double v = 0.0;
    try {
      v = item.as<double>();
    } catch (const YAML::Exception&) {
      r.fail(key, "holds '" + (item.IsScalar() ? item.Scalar() : std::string("a list")) +
                      "', which is not a number");
    }
    if (!std::isfinite(v)) r.fail(key, "holds a NaN or infinite value");
    values.push_back(v);
  }
  return values;
}

}  // namespace

Eigen::Isometry3d load_pose_file(const std::string& file) {
  YamlReader root = YamlReader::load_file(file);
  const Eigen::Isometry3d T = read_pose(root);
  root.finish();
  return T;
}

Eigen::Isometry3d read_pose(YamlReader& root) {
  const bool has_matrix = root.has("matrix");
  const bool has_parts = root.has("translation") || root.has("rotation_xyzw");
  if (has_matrix == has_parts) {
    root.fail("matrix", "a pose holds either 'matrix' or 'translation' with 'rotation_xyzw'");
  }

  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (has_matrix) {
    const std::vector<double> v = read_numbers(root, "matrix", 16);
    const Eigen::Matrix4d M =
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
      root.fail("matrix", "last row must be 0 0 0 1");
    }
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if (!core::geometry::is_rotation(R, kRotationTolerance)) {
      std::ostringstream os;
      os << "rotation part is not orthonormal with det +1 (|R^T R - I| = "
         << (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff()
         << ", det = " << R.determinant() << ")";
      root.fail("matrix", os.str());
    }
    // Re-orthonormalise the typed-in rotation to machine precision.
    T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
    T.translation() = M.topRightCorner<3, 1>();
  } else {
    if (!root.has("translation")) root.fail("translation", "is missing");
    if (!root.has("rotation_xyzw")) root.fail("rotation_xyzw", "is missing");
    const std::vector<double> t = read_numbers(root, "translation", 3);
    const std::vector<double> q = read_numbers(root, "rotation_xyzw", 4);
    const Eigen::Vector4d q_xyzw(q[0], q[1], q[2], q[3]);
    if (std::abs(q_xyzw.norm() - 1.0) > kQuaternionNormTolerance) {
      std::ostringstream os;
      os << "must be a unit quaternion, its norm is " << q_xyzw.norm();
      root.fail("rotation_xyzw", os.str());
    }
    T = core::geometry::pose_from_translation_quaternion(Eigen::Vector3d(t[0], t[1], t[2]), q_xyzw);
  }
  return T;
}

}  // namespace posetriage::experiments::config
