#include "robot/remote/wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace posetriage::robot::remote {

namespace {

// The wire's byte order is little-endian; so is every machine this builds for.
static_assert(sizeof(float) == 4, "float32 on the wire");

template <typename T>
std::string to_bytes(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

template <typename T>
std::vector<T> from_bytes(const std::string& bytes, std::size_t count, const std::string& field) {
  if (bytes.size() != count * sizeof(T)) {
    throw ProtocolError("frame." + field + ": " + std::to_string(bytes.size()) +
                        " bytes, expected " + std::to_string(count * sizeof(T)));
  }
  std::vector<T> values(count);
  if (count > 0) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

// The length of the valid UTF-8 sequence at text[i], or 0 if there is none (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t utf8_length(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

}  // namespace

std::string clip_text(const std::string& text, std::size_t max_bytes) {
  std::string out;
  out.reserve(std::min(text.size(), max_bytes));
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t n = utf8_length(text, i);
    if (out.size() + std::max<std::size_t>(n, 1) > max_bytes) break;
    if (n == 0) {
      out += '?';
      ++i;
    } else {
      out.append(text, i, n);
      i += n;
    }
  }
  if (i < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

void put_pose(const Eigen::Isometry3d& T, wire::Pose* out) {
  out->clear_m();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out->add_m(T.matrix()(r, c));
  }
}

Eigen::Isometry3d get_pose(const wire::Pose& pose, const std::string& field) {
  if (pose.m_size() != 12) {
    throw ProtocolError(field + ": a pose has 12 values (3 x 4, row-major), got " +
                        std::to_string(pose.m_size()));
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double v = pose.m(4 * r + c);
      if (!std::isfinite(v))
        throw ProtocolError(field + ": value " + std::to_string(4 * r + c) + " is not finite");
      T.matrix()(r, c) = v;
    }
  }
  const Eigen::Matrix3d R = T.linear();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || R.determinant() < 0.0)
    throw ProtocolError(field + ": the rotation is not a proper rotation");
  return T;
}

void put_frame(const Frame& f, const wire::Capture& what, wire::Frame* out) {
  out->Clear();
  out->set_width(static_cast<std::uint32_t>(f.depth.width));
  out->set_height(static_cast<std::uint32_t>(f.depth.height));
  out->set_fx(f.K.fx);
  out->set_fy(f.K.fy);
  out->set_cx(f.K.cx);
  out->set_cy(f.K.cy);
  put_pose(f.T_world_cam, out->mutable_t_world_cam());
  out->set_stamp(f.stamp);
  out->set_encoding(what.encoding());
  if (what.encoding() == wire::UINT16_MM) {
    std::vector<std::uint16_t> mm(f.depth.depth.size());
    for (std::size_t i = 0; i < mm.size(); ++i) {
      const double z = f.depth.depth[i];
      mm[i] = z > 0.0 ? static_cast<std::uint16_t>(std::min(65535.0, std::round(1000.0 * z))) : 0;
    }
    out->set_depth(to_bytes(mm));
  } else {
    out->set_depth(to_bytes(f.depth.depth));
  }
  if (what.with_rgb()) out->set_rgb(to_bytes(f.rgb));
  if (what.with_segmentation()) out->set_segmentation(to_bytes(f.segmentation));
  if (what.with_points()) out->set_points(to_bytes(f.xyz));
}

Frame get_frame(const wire::Frame& in) {
  if (in.width() == 0 || in.height() == 0 || in.width() > kMaxImageSide ||
      in.height() > kMaxImageSide) {
    throw ProtocolError("frame: size " + std::to_string(in.width()) + " x " +
                        std::to_string(in.height()) + " is out of range");
  }
  Frame f;
  const std::size_t n = static_cast<std::size_t>(in.width()) * in.height();
  f.depth.width = f.K.width = static_cast<int>(in.width());
  f.depth.height = f.K.height = static_cast<int>(in.height());
  if (!(in.fx() > 0.0) || !(in.fy() > 0.0) || !std::isfinite(in.fx()) || !std::isfinite(in.fy()) ||
      !std::isfinite(in.cx()) || !std::isfinite(in.cy())) {
    throw ProtocolError("frame: the intrinsics must be finite with positive focal lengths");
  }
  f.K.fx = in.fx();
  f.K.fy = in.fy();
  f.K.cx = in.cx();
  f.K.cy = in.cy();
  f.T_world_cam = get_pose(in.t_world_cam(), "frame.T_world_cam");
  if (!std::isfinite(in.stamp())) throw ProtocolError("frame.stamp: not finite");
  f.stamp = in.stamp();
  if (in.encoding() == wire::UINT16_MM) {
    const std::vector<std::uint16_t> mm = from_bytes<std::uint16_t>(in.depth(), n, "depth");
    f.depth.depth.resize(n);
    for (std::size_t i = 0; i < n; ++i) f.depth.depth[i] = 0.001f * mm[i];
  } else if (in.encoding() == wire::FLOAT32_M) {
    f.depth.depth = from_bytes<float>(in.depth(), n, "depth");
  } else {
    throw ProtocolError("frame.encoding: unknown value " + std::to_string(in.encoding()));
  }
  if (!in.rgb().empty()) f.rgb = from_bytes<std::uint8_t>(in.rgb(), 3 * n, "rgb");
  if (!in.segmentation().empty())
    f.segmentation = from_bytes<std::int32_t>(in.segmentation(), n, "segmentation");
  if (!in.points().empty()) f.xyz = from_bytes<float>(in.points(), 3 * n, "points");
  return f;
}

void put_scene_info(const SceneInfo& info, wire::SceneInfo* out) {
  out->set_object(clip_text(info.object, kMaxNameBytes));
  out->set_object_id(info.object_id);
  out->set_region_x(info.region_centre.x());
  out->set_region_y(info.region_centre.y());
  out->set_region_radius(info.region_radius);
  out->set_region_z_min(info.region_z_min);
  out->set_region_z_max(info.region_z_max);
  put_pose(info.T_world_object_init, out->mutable_t_world_object_init());
  if (info.has_truth) put_pose(info.T_world_object_truth, out->mutable_t_world_object_truth());
}

SceneInfo get_scene_info(const wire::SceneInfo& in) {
  SceneInfo info;
  if (in.object().size() > kMaxNameBytes) {
    throw ProtocolError("scene.object: " + std::to_string(in.object().size()) + " bytes, at most " +
                        std::to_string(kMaxNameBytes));
  }
  info.object = in.object();
  // Ids in segmentation images: 0 is the table and background, the target's is positive.
  if (in.object_id() <= 0)
    throw ProtocolError("scene.object_id: must be positive, got " + std::to_string(in.object_id()));
  info.object_id = in.object_id();
  info.region_centre = {in.region_x(), in.region_y()};
  info.region_radius = in.region_radius();
  info.region_z_min = in.region_z_min();
  info.region_z_max = in.region_z_max();
  if (!std::isfinite(info.region_centre.x()) || !std::isfinite(info.region_centre.y()) ||
      !(info.region_radius > 0.0) || !std::isfinite(info.region_radius) ||
      !(info.region_z_max > info.region_z_min) || !std::isfinite(info.region_z_min) ||
      !std::isfinite(info.region_z_max)) {
    throw ProtocolError(
        "scene: the target region must be finite with a positive radius and height");
  }
  info.T_world_object_init = get_pose(in.t_world_object_init(), "scene.T_world_object_init");
  info.has_truth = in.has_t_world_object_truth();
  if (info.has_truth)
    info.T_world_object_truth = get_pose(in.t_world_object_truth(), "scene.T_world_object_truth");
  return info;
}

void put_arm_state(const ArmState& state, wire::ArmState* out) {
  for (int i = 0; i < 7; ++i) out->add_q(state.q[i]);
  put_pose(state.T_world_ee, out->mutable_t_world_ee());
  put_pose(state.T_world_base, out->mutable_t_world_base());
}

ArmState get_arm_state(const wire::ArmState& in) {
  if (in.q_size() != 7)
    throw ProtocolError("state.q: 7 joint angles expected, got " + std::to_string(in.q_size()));
  ArmState s;
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(in.q(i)))
      throw ProtocolError("state.q: joint " + std::to_string(i + 1) + " is not finite");
    s.q[i] = in.q(i);
  }
  s.T_world_ee = get_pose(in.t_world_ee(), "state.T_world_ee");
  s.T_world_base = get_pose(in.t_world_base(), "state.T_world_base");
  return s;
}

std::string status_name(wire::Status status) {
  const std::string name = wire::Status_Name(status);
  return name.empty() ? "status " + std::to_string(static_cast<int>(status)) : name;
}

}  // namespace posetriage::robot::remote
