#include "core/mitigation/robust_icp.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <nlopt.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/kdtree.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/icp_scene.hpp"
#include "core/timing.hpp"

namespace posetriage::core::mitigation {

namespace {

void require(bool ok, const std::string& key, const std::string& message) {
  if (!ok) throw InputError("robust_icp." + key, message);
}

// Mean distance of the model's points from their centroid: the depth scale of the starts.
double mean_radius(const std::vector<Eigen::Vector3d>& model, const Eigen::Vector3d& c) {
  if (model.empty()) return 0.0;
  double sum = 0.0;
  for (const Eigen::Vector3d& p : model) sum += (p - c).norm();
  return sum / static_cast<double>(model.size());
}

// The starts in the order they run: the estimate, the hypothesis, then the data's.
std::vector<Eigen::Isometry3d> starts_of(const Input& input, const RobustIcpConfig& config,
                                         const std::vector<Eigen::Vector3d>& scene) {
  std::vector<Eigen::Isometry3d> starts{input.T_scene_model};
  if (!input.T_scene_model_init.isApprox(input.T_scene_model, 1e-12))
    starts.push_back(input.T_scene_model_init);
  if (config.yaw_starts < 1 || scene.empty()) return starts;
  const std::vector<Eigen::Vector3d>& model = input.model->points();
  const Eigen::Vector3d model_centre = geometry::centroid(model);
  const double radius = mean_radius(model, model_centre);
  const Eigen::Vector3d c = geometry::centroid(scene);
  // The scene frame is the camera's: the ray through the cloud's centroid leaves the origin.
  const Eigen::Vector3d ray =
      c.norm() > 0.0 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d::UnitZ();
  for (const double offset : config.depth_offsets) {
    const std::vector<Eigen::Vector3d> at{c + offset * radius * ray};
    for (const Eigen::Isometry3d& prior : {input.T_scene_model, input.T_scene_model_init}) {
      for (const Eigen::Isometry3d& T :
           centroid_starts(model_centre, at, prior.linear(), input.up_scene, config.yaw_starts))
        starts.push_back(T);
    }
  }
  return starts;
}

// `mask` (w x h cells, row-major) closed by one cell: dilated, then eroded, by the 3 x 3
// neighbourhood; cells outside the grid count as unset. `grown` is scratch space.
void close_cells(std::vector<char>& mask, std::vector<char>& grown, int w, int h) {
  const auto at = [&](const std::vector<char>& m, int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && m[static_cast<std::size_t>(y * w + x)] != 0;
  };
  grown.assign(mask.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool any = false;
      for (int dy = -1; dy <= 1 && !any; ++dy)
        for (int dx = -1; dx <= 1 && !any; ++dx) any = at(mask, x + dx, y + dy);
      grown[static_cast<std::size_t>(y * w + x)] = any;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) all = at(grown, x + dx, y + dy);
      mask[static_cast<std::size_t>(y * w + x)] = all;
    }
}

// Derivative-free search of the image cost about `start`: a rotation vector about the placed
// model's centroid and a translation. Returns the best pose found and its cost.
using PoseCost = std::function<double(const Eigen::Isometry3d&)>;

std::pair<Eigen::Isometry3d, double> image_search(const PoseCost& agreement,
                                                  const Eigen::Isometry3d& start,
                                                  const Eigen::Vector3d& model_centre,
                                                  int evaluations) {
  const Eigen::Vector3d c = start * model_centre;
  const std::function<Eigen::Isometry3d(const std::vector<double>&)> place =
      [&](const std::vector<double>& x) {
        const Eigen::Vector3d w(x[0], x[1], x[2]);
        Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
        if (w.norm() > 0.0)
          turn.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
        turn.translation() = c + Eigen::Vector3d(x[3], x[4], x[5]) - turn.linear() * c;
        return Eigen::Isometry3d(turn * start);
      };
  const std::function<double(const std::vector<double>&)> objective =
      [&](const std::vector<double>& x) { return agreement(place(x)); };
  nlopt::opt opt(nlopt::LN_NELDERMEAD, 6);
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) {
        return (*static_cast<const std::function<double(const std::vector<double>&)>*>(data))(x);
      },
      const_cast<void*>(static_cast<const void*>(&objective)));
  opt.set_initial_step({0.1, 0.1, 0.1, 0.01, 0.01, 0.01});
  opt.set_lower_bounds({-1.0, -1.0, -1.0, -0.1, -0.1, -0.1});
  opt.set_upper_bounds({1.0, 1.0, 1.0, 0.1, 0.1, 0.1});
  opt.set_maxeval(evaluations);
  opt.set_xtol_abs(1e-5);
  std::vector<double> x(6, 0.0);
  double best = agreement(start);
  try {
    double f = best;
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // NLopt stops with an exception on round-off; x holds the best point it reached.
  }
  const double found = agreement(place(x));
  if (found < best) return {place(x), found};
  return {start, best};
}

// The search of image_search from each of `starts`, each followed by up to `restarts` fresh
// searches from its result while they improve; the least cost found. Adds one evaluation per
// start to `evaluations`.
std::pair<Eigen::Isometry3d, double> search_from(const PoseCost& cost,
                                                 const std::vector<Eigen::Isometry3d>& starts,
                                                 const Eigen::Vector3d& model_centre,
                                                 const RobustIcpConfig& config, int& evaluations) {
  std::pair<Eigen::Isometry3d, double> best{starts.front(),
                                            std::numeric_limits<double>::infinity()};
  for (const Eigen::Isometry3d& from : starts) {
    auto [T, c] = image_search(cost, from, model_centre, config.image_evaluations);
    for (int k = 0; k < config.image_restarts; ++k) {
      const auto [again, again_cost] =
          image_search(cost, T, model_centre, config.image_evaluations);
      if (!(again_cost < c)) break;
      T = again;
      c = again_cost;
    }
    ++evaluations;
    if (c < best.second) best = {T, c};
  }
  return best;
}

// The camera pose (world, OpenCV: z along the view, y away from `up`) at `distance` from
// `centre`, `elevation` above the plane of normal `up`, turned by `azimuth` about `up` from the
// horizontal direction towards `from`.
Eigen::Isometry3d view_pose(const Eigen::Vector3d& centre, const Eigen::Vector3d& up,
                            const Eigen::Vector3d& from, double azimuth, double elevation,
                            double distance) {
  Eigen::Vector3d e1 = (from - centre) - (from - centre).dot(up) * up;
  if (e1.norm() < 1e-9) e1 = up.unitOrthogonal();
  e1.normalize();
  const Eigen::Vector3d e2 = up.cross(e1);
  const Eigen::Vector3d horizontal = std::cos(azimuth) * e1 + std::sin(azimuth) * e2;
  return look_at(centre + distance * (std::cos(elevation) * horizontal + std::sin(elevation) * up),
                 centre, up);
}

// The target's points of a view, in its camera's frame: rays that pass within `reach` of
// `centre` (world), at most `slack` nearer or farther than the sphere of that radius, and not
// within `clearance` of the table (normal `up`, through height `table`); below the table is kept,
// since only a reflection can be measured there.
std::vector<Eigen::Vector3d> view_target(const View& view, const Eigen::Vector3d& centre,
                                         double reach, double slack, const Eigen::Vector3d& up,
                                         double table, double clearance) {
  const Eigen::Isometry3d T_cam_world = view.T_world_cam.inverse();
  const Eigen::Vector3d eye = view.T_world_cam.translation();
  std::vector<Eigen::Vector3d> kept;
  for (const Eigen::Vector3d& p : view.points_world.points) {
    if (!p.allFinite() || std::abs(up.dot(p) - table) < clearance) continue;
    const Eigen::Vector3d ray = p - eye;
    const double length = ray.norm();
    if (!(length > 0.0)) continue;
    const Eigen::Vector3d d = ray / length;
    const double along = (centre - eye).dot(d);
    if ((centre - eye - along * d).norm() > reach) continue;
    if (std::abs(length - along) > reach + slack) continue;
    kept.push_back(T_cam_world * p);
  }
  return kept;
}

}  // namespace

ImageAgreement::ImageAgreement(const geometry::PinholeCamera& camera,
                               const std::vector<Eigen::Vector3d>& scene,
                               const std::vector<Eigen::Vector3d>& model, int cell_pixels,
                               double depth_cap, double depth_weight)
    : camera_(camera),
      model_(model),
      cell_(std::max(1, cell_pixels)),
      depth_cap_(depth_cap),
      depth_weight_(depth_weight) {
  columns_ = (camera.width + cell_ - 1) / cell_;
  rows_ = (camera.height + cell_ - 1) / cell_;
  const std::size_t cells = static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_);
  observed_.assign(cells, 0);
  stamp_.assign(cells, 0);
  front_.assign(cells, 0.0);
  for (const Eigen::Vector3d& p : scene) {
    const int c = cell_of(p);
    scene_cell_.push_back(c);
    scene_depth_.push_back(p.z());
    if (c >= 0) observed_[static_cast<std::size_t>(c)] = 1;
  }
  // Closed as the model's projection is: a sampled scene cloud leaves holes as well.
  close_cells(observed_, grown_, columns_, rows_);
  for (const char o : observed_) observed_cells_ += o != 0;
}

int ImageAgreement::cell_of(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0.0)) return -1;
  const double u = camera_.fx * p.x() / p.z() + camera_.cx + 0.5,
               v = camera_.fy * p.y() / p.z() + camera_.cy + 0.5;
  if (!(u >= 0.0 && v >= 0.0 && u < camera_.width && v < camera_.height)) return -1;
  return (static_cast<int>(v) / cell_) * columns_ + static_cast<int>(u) / cell_;
}

double ImageAgreement::cost(const Eigen::Isometry3d& T) const {
  if (scene_depth_.empty()) return 2.0;
  if (++epoch_ == 0) {  // the stamps wrapped round: start them again
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    epoch_ = 1;
  }
  std::size_t model_cells = 0, shared = 0;
  double lowest = std::numeric_limits<double>::infinity();
  int c0 = columns_, c1 = -1, r0 = rows_, r1 = -1;  // the cells the projection spans
  for (const Eigen::Vector3d& p : model_) {
    const Eigen::Vector3d q = T * p;
    if (support_weight_ > 0.0) lowest = std::min(lowest, up_.dot(q) + offset_);
    const int c = cell_of(q);
    if (c < 0) continue;
    const std::size_t k = static_cast<std::size_t>(c);
    if (stamp_[k] != epoch_) {
      stamp_[k] = epoch_;
      front_[k] = q.z();
      c0 = std::min(c0, c % columns_);
      c1 = std::max(c1, c % columns_);
      r0 = std::min(r0, c / columns_);
      r1 = std::max(r1, c / columns_);
    } else if (depth_weight_ > 0.0) {
      front_[k] = std::min(front_[k], q.z());
    }
  }
  // The projection's cells closed: a sparse model cloud leaves holes inside its silhouette
  // that are not the object's.
  if (c1 >= 0) {
    const int w = c1 - c0 + 3, h = r1 - r0 + 3;  // a cell of margin on each side
    mask_.assign(static_cast<std::size_t>(w * h), 0);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        mask_[static_cast<std::size_t>((r - r0 + 1) * w + (c - c0 + 1))] =
            stamp_[static_cast<std::size_t>(r * columns_ + c)] == epoch_;
    close_cells(mask_, grown_, w, h);
    for (int y = 1; y < h - 1; ++y)
      for (int x = 1; x < w - 1; ++x) {
        if (!mask_[static_cast<std::size_t>(y * w + x)]) continue;
        ++model_cells;
        shared += observed_[static_cast<std::size_t>((r0 + y - 1) * columns_ + (c0 + x - 1))] != 0;
      }
  }
  const double iou =
      static_cast<double>(shared) / static_cast<double>(model_cells + observed_cells_ - shared);
  double depth = 0.0;
  // Without a depth term (the default) its loop over the scene points is skipped: the cost is
  // the same to the bit.
  for (std::size_t i = 0; depth_weight_ > 0.0 && i < scene_depth_.size(); ++i) {
    const int c = scene_cell_[i];
    if (c >= 0 && stamp_[static_cast<std::size_t>(c)] == epoch_) {
      depth +=
          std::min(std::abs(scene_depth_[i] - front_[static_cast<std::size_t>(c)]), depth_cap_) /
          depth_cap_;
    } else {
      depth += 1.0;
    }
  }
  double support = 0.0;
  if (support_weight_ > 0.0 && std::isfinite(lowest))
    support = support_weight_ * std::min(std::abs(lowest), support_cap_) / support_cap_;
  return (1.0 - iou) + depth_weight_ * depth / static_cast<double>(scene_depth_.size()) + support;
}

void validate(const RobustIcpConfig& c) {
  require(!c.schedule.empty(), "schedule", "name at least one correspondence distance");
  for (std::size_t k = 0; k < c.schedule.size(); ++k) {
    require(std::isfinite(c.schedule[k]) && c.schedule[k] > 0.0, "schedule",
            "distances must be > 0 m");
    require(k == 0 || c.schedule[k] < c.schedule[k - 1], "schedule",
            "distances must strictly decrease");
  }
  require(c.stage_iterations >= 1 && c.stage_iterations <= 1000, "stage_iterations",
          "must be in [1, 1000]");
  require(c.yaw_starts >= 0 && c.yaw_starts <= 36, "yaw_starts", "must be in [0, 36]");
  for (const double d : c.depth_offsets)
    require(std::isfinite(d) && d >= 0.0 && d <= 4.0, "depth_offsets",
            "offsets must be in [0, 4] model radii");
  require(c.yaw_starts == 0 || !c.depth_offsets.empty(), "depth_offsets",
          "name at least one offset (or set yaw_starts: 0)");
  require(std::isfinite(c.inlier_distance) && c.inlier_distance > 0.0, "inlier_distance",
          "must be > 0 m");
  require(c.image_evaluations >= 0 && c.image_evaluations <= 100000, "image_evaluations",
          "must be in [0, 100000]");
  require(c.image_restarts >= 0 && c.image_restarts <= 20, "image_restarts", "must be in [0, 20]");
  require(std::isfinite(c.depth_weight) && c.depth_weight >= 0.0, "depth_weight", "must be >= 0");
  require(std::isfinite(c.support_weight) && c.support_weight >= 0.0, "support_weight",
          "must be >= 0");
  require(std::isfinite(c.support_cap) && c.support_cap > 0.0, "support_cap", "must be > 0 m");
  require(c.cell_pixels >= 1 && c.cell_pixels <= 64, "cell_pixels", "must be in [1, 64]");
  require(std::isfinite(c.depth_cap) && c.depth_cap > 0.0, "depth_cap", "must be > 0 m");
  require(c.min_consensus >= 0.0 && c.min_consensus <= 1.0, "min_consensus", "must be in [0, 1]");
  require(c.views >= 0 && c.views <= 8, "views", "must be in [0, 8]");
  require(c.views == 0 || !c.view_azimuths.empty(), "view_azimuths",
          "name at least one direction (or set views: 0)");
  for (const double a : c.view_azimuths)
    require(std::isfinite(a) && std::abs(a) <= 180.0, "view_azimuths",
            "turns must be in [-180, 180] deg");
  require(std::isfinite(c.view_elevation) && c.view_elevation >= 10.0 && c.view_elevation <= 80.0,
          "view_elevation", "must be in [10, 80] deg");
  require(std::isfinite(c.view_distance) && c.view_distance >= 0.1 && c.view_distance <= 2.0,
          "view_distance", "must be in [0.1, 2] m");
  require(std::isfinite(c.view_margin) && c.view_margin >= 0.0 && c.view_margin <= 0.2,
          "view_margin", "must be in [0, 0.2] m");
  require(
      std::isfinite(c.view_depth_slack) && c.view_depth_slack >= 0.0 && c.view_depth_slack <= 0.5,
      "view_depth_slack", "must be in [0, 0.5] m");
  require(std::isfinite(c.table_clearance) && c.table_clearance >= 0.0 && c.table_clearance <= 0.05,
          "table_clearance", "must be in [0, 0.05] m");
}

double consensus(const registration::ModelIndex& model, const std::vector<Eigen::Vector3d>& scene,
                 const Eigen::Isometry3d& T_scene_model, double distance) {
  if (scene.empty()) return 0.0;
  const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
  const double d2 = distance * distance;
  std::size_t explained = 0;
  for (const Eigen::Vector3d& p : scene) {
    if (model.tree().nearest(T_model_scene * p).squared_distance <= d2) ++explained;
  }
  return static_cast<double>(explained) / static_cast<double>(scene.size());
}

RobustIcp::RobustIcp(const RobustIcpConfig& config, ViewSource* views)
    : config_(config), views_(views) {
  validate(config_);
}

Result RobustIcp::run(const Input& input, const Budget& budget) {
  if (input.model == nullptr) throw InputError("robust_icp", "the input has no model");
  const auto start = std::chrono::steady_clock::now();
  Result r;
  r.T_scene_model = input.T_scene_model;
  r.scene = input.scene;
  r.scene.normals.clear();
  const auto stop = [&](StopReason reason, const std::string& message) {
    r.stop = reason;
    r.message = message;
    r.ms = ms_since(start);
    return r;
  };
  const registration::IcpScene prepared(input.scene, input.icp.voxel_size);
  const std::vector<Eigen::Vector3d>& points = prepared.points();
  if (points.size() < 10) {
    return stop(StopReason::not_applicable,
                "the scene cloud has " + std::to_string(points.size()) + " finite points");
  }
  double best = consensus(*input.model, points, input.T_scene_model, config_.inlier_distance);
  const double incoming = best;
  r.trace.push_back({"incoming estimate", best, ms_since(start), input.T_scene_model});
  StopReason reason = StopReason::finished;
  const std::vector<Eigen::Isometry3d> starts = starts_of(input, config_, points);
  for (std::size_t s = 0; s < starts.size(); ++s) {
    if (const std::optional<StopReason> spent = budget_spent(budget, r.evaluations, start)) {
      reason = *spent;
      break;
    }
    const auto step_start = std::chrono::steady_clock::now();
    registration::IcpConfig stage = input.icp;
    stage.max_iterations = config_.stage_iterations;
    registration::IcpResult fit;
    fit.T_scene_model = starts[s];
    for (const double distance : config_.schedule) {
      stage.max_correspondence_distance = distance;
      const registration::IcpResult next =
          registration::icp(*input.model, prepared, fit.T_scene_model, stage);
      if (next.status == registration::IcpStatus::too_few_correspondences ||
          next.status == registration::IcpStatus::too_few_points)
        break;
      fit = next;
    }
    ++r.evaluations;
    const double score =
        consensus(*input.model, points, fit.T_scene_model, config_.inlier_distance);
    r.trace.push_back(
        {"start " + std::to_string(s + 1), score, ms_since(step_start), fit.T_scene_model});
    if (score > best) {
      best = score;
      r.T_scene_model = fit.T_scene_model;
      r.icp = fit;
    }
  }
  if (input.camera && config_.image_evaluations > 0 && reason == StopReason::finished) {
    const auto step_start = std::chrono::steady_clock::now();
    ImageAgreement agreement(*input.camera, points, input.model->points(), config_.cell_pixels,
                             config_.depth_cap, config_.depth_weight);
    if (config_.support_weight > 0.0 && input.support)
      agreement.set_support(input.support->normal, input.support->offset, config_.support_cap,
                            config_.support_weight);
    const Eigen::Vector3d model_centre = geometry::centroid(input.model->points());
    double model_radius = 0.0;
    for (const Eigen::Vector3d& p : input.model->points())
      model_radius = std::max(model_radius, (p - model_centre).norm());
    const PoseCost single = [&agreement](const Eigen::Isometry3d& T) { return agreement.cost(T); };
    const Eigen::Isometry3d best_start = r.T_scene_model;
    auto [chosen, best_cost] =
        search_from(single, {best_start, input.T_scene_model, input.T_scene_model_init},
                    model_centre, config_, r.evaluations);
    r.T_scene_model = chosen;
    r.refit = false;  // ICP on the captured cloud would undo the image search
    best = consensus(*input.model, points, chosen, config_.inlier_distance);
    r.trace.push_back({"image agreement", -best_cost, ms_since(step_start), chosen});
    const int allowed =
        budget.max_views > 0 ? std::min(config_.views, budget.max_views) : config_.views;
    if (views_ != nullptr && allowed > 0 && input.support) {
      // The other views, planned round the pose found.
      const Eigen::Isometry3d& T_ws = input.T_world_scene;
      const Eigen::Vector3d up = (T_ws.linear() * input.support->normal).normalized();
      const double table = up.dot(T_ws * (-input.support->offset * input.support->normal));
      const Eigen::Vector3d centre = T_ws * (chosen * model_centre);
      const double reach = model_radius + config_.view_margin;
      std::vector<std::pair<Eigen::Isometry3d, std::unique_ptr<ImageAgreement>>> others;
      for (const double azimuth : config_.view_azimuths) {
        if (r.views >= allowed) break;
        const auto view_start = std::chrono::steady_clock::now();
        const ViewAttempt attempt = views_->capture_from(
            view_pose(centre, up, T_ws.translation(), azimuth * M_PI / 180.0,
                      config_.view_elevation * M_PI / 180.0, config_.view_distance));
        if (!attempt.view) continue;
        ++r.views;
        const View& view = *attempt.view;
        if (!view.camera) continue;
        std::vector<Eigen::Vector3d> seen = view_target(
            view, centre, reach, config_.view_depth_slack, up, table, config_.table_clearance);
        r.trace.push_back({"view " + std::to_string(r.views) + ": " + std::to_string(seen.size()) +
                               " target points",
                           static_cast<double>(seen.size()), ms_since(view_start), chosen});
        if (seen.size() < 10) continue;
        auto view_agreement = std::make_unique<ImageAgreement>(
            *view.camera, seen, input.model->points(), config_.cell_pixels, config_.depth_cap,
            config_.depth_weight);
        others.emplace_back(view.T_world_cam.inverse() * T_ws, std::move(view_agreement));
      }
      r.scene_is_input_view = true;
      if (!others.empty()) {
        const auto views_start = std::chrono::steady_clock::now();
        const PoseCost all = [&](const Eigen::Isometry3d& T) {
          double c = agreement.cost(T);
          for (const auto& [T_view_scene, a] : others) c += a->cost(T_view_scene * T);
          return c;
        };
        const auto [T, cost] =
            search_from(all, {chosen, best_start, input.T_scene_model, input.T_scene_model_init},
                        model_centre, config_, r.evaluations);
        r.T_scene_model = T;
        best = consensus(*input.model, points, T, config_.inlier_distance);
        r.trace.push_back({"agreement in " + std::to_string(others.size() + 1) + " images", -cost,
                           ms_since(views_start), T});
      }
    }
  }
  r.score = best;
  r.metrics = metrics::alignment_metrics(input.model->tree(), r.scene.points, r.T_scene_model,
                                         input.metrics);
  std::ostringstream what;
  what << (r.refit ? "the best ICP start" : "the image search's pose") << " explains "
       << 100.0 * best << " % of the scene points within " << 1000.0 * config_.inlier_distance
       << " mm (the incoming estimate " << 100.0 * incoming << " %) after " << r.evaluations
       << " evaluations";
  if (r.views > 0) what << " and " << r.views << " views";
  if (config_.min_consensus > 0.0 && best < config_.min_consensus) {
    r.T_scene_model = input.T_scene_model;
    return stop(StopReason::failed, what.str() + ", below min_consensus");
  }
  return stop(reason, what.str());
}

}  // namespace posetriage::core::mitigation
