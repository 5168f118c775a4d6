#include "experiments/dataset/sample_table.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/error.hpp"
#include "experiments/dataset/h5_file.hpp"

namespace posetriage::experiments::dataset {

std::string to_string(RejectReason reason) {
  switch (reason) {
    case RejectReason::not_in_view:
      return "target not in view";
    case RejectReason::occlusion_failed:
      return "occluder placement failed";
    case RejectReason::few_points:
      return "fewer than N points in the target crop";
    case RejectReason::few_clean_points:
      return "fewer than N points in the clean crop";
  }
  return "unknown";
}

namespace {

// Calls f(name, column, values per sample) for every /samples column of `t`; `points` is N.
template <class Table, class F>
void for_each_column(Table& t, F&& f) {
  const std::size_t cloud = static_cast<std::size_t>(t.points) * 3;
  f("sample_index", t.sample_index, 1);
  f("sample_seed", t.sample_seed, 1);
  f("error_case", t.error_case, 1);
  f("object_id", t.object_id, 1);
  f("scene_points", t.scene_points, cloud);
  f("clean_points", t.clean_points, cloud);
  f("T_cam_object", t.T_cam_object, 16);
  f("T_cam_object_init", t.T_cam_object_init, 16);
  f("T_cam_object_icp", t.T_cam_object_icp, 16);
  f("metrics/fitness_1", t.fitness_1, 1);
  f("metrics/fitness_2", t.fitness_2, 1);
  f("metrics/rmse_inlier", t.rmse_inlier, 1);
  f("metrics/d_model_scene", t.d_model_scene, 1);
  f("metrics/d_scene_model", t.d_scene_model, 1);
  f("metrics/chamfer", t.chamfer, 1);
  f("add", t.add, 1);
  f("adds", t.adds, 1);
  f("adds_hypothesis", t.adds_hypothesis, 1);
  f("visible_fraction", t.visible_fraction, 1);
  f("icp_converged", t.icp_converged, 1);
  f("icp_iterations", t.icp_iterations, 1);
  f("crop_points", t.crop_points, 1);
  f("artifact_pixels", t.artifact_pixels, 1);
  f("bop_scene_id", t.bop_scene_id, 1);
  f("bop_im_id", t.bop_im_id, 1);
  f("grasp_outcome", t.grasp_outcome, 1);
  f("grasp_lift", t.grasp_lift, 1);
}

std::vector<std::size_t> dims_of(const std::string& name, std::size_t n, std::size_t per_sample,
                                 int points) {
  if (per_sample == 16) return {n, 4, 4};
  if (name == "scene_points" || name == "clean_points")
    return {n, static_cast<std::size_t>(points), 3};
  return {n};
}

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, float>)
    return "float32";
  else if constexpr (std::is_same_v<T, double>)
    return "float64";
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return "int8";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "int32";
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return "uint8";
  else
    return "uint64";
}

template <class T>
void reorder(std::vector<T>& column, const std::vector<std::size_t>& order,
             std::size_t per_sample) {
  std::vector<T> sorted(column.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    std::copy_n(column.begin() + order[k] * per_sample, per_sample,
                sorted.begin() + k * per_sample);
  }
  column.swap(sorted);
}

}  // namespace

const std::vector<ColumnSpec>& sample_columns() {
  static const std::vector<ColumnSpec> columns = [] {
    std::vector<ColumnSpec> c;
    SampleTable t;
    for_each_column(t, [&](const char* name, auto& column, std::size_t per_sample) {
      using T = typename std::decay_t<decltype(column)>::value_type;
      std::vector<int> shape;
      if (per_sample == 16)
        shape = {4, 4};
      else if (std::string(name).find("points") != std::string::npos &&
               std::string(name) != "crop_points")
        shape = {0, 3};
      c.push_back({name, type_name<T>(), shape});
    });
    return c;
  }();
  return columns;
}

void SampleTable::append(const SampleTable& other) {
  if (other.size() == 0 && other.rejected_index.empty()) return;
  if (size() == 0 && rejected_index.empty()) points = other.points;
  if (other.points != points)
    throw core::InputError("samples", "point counts differ between tables");
  for_each_column(*this, [&](const char* name, auto& column, std::size_t) {
    // The same column of `other`, found by walking it in the same order.
    for_each_column(other, [&](const char* other_name, const auto& source, std::size_t) {
      if constexpr (std::is_same_v<std::decay_t<decltype(column)>,
                                   std::decay_t<decltype(source)>>) {
        if (std::string(name) == other_name)
          column.insert(column.end(), source.begin(), source.end());
      }
    });
  });
  rejected_index.insert(rejected_index.end(), other.rejected_index.begin(),
                        other.rejected_index.end());
  rejected_reason.insert(rejected_reason.end(), other.rejected_reason.begin(),
                         other.rejected_reason.end());
}

void SampleTable::sort_by_index() {
  std::vector<std::size_t> order(size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return sample_index[a] < sample_index[b]; });
  for_each_column(*this, [&](const char*, auto& column, std::size_t per_sample) {
    reorder(column, order, per_sample);
  });
  std::vector<std::size_t> rejected(rejected_index.size());
  std::iota(rejected.begin(), rejected.end(), 0);
  std::sort(rejected.begin(), rejected.end(),
            [&](std::size_t a, std::size_t b) { return rejected_index[a] < rejected_index[b]; });
  reorder(rejected_index, rejected, 1);
  reorder(rejected_reason, rejected, 1);
}

void SampleTable::write(H5File& file) const {
  const std::size_t n = size();
  for_each_column(*this, [&](const char* name, const auto& column, std::size_t per_sample) {
    file.write("/samples/" + std::string(name), column, dims_of(name, n, per_sample, points));
  });
  file.set_attribute("/samples", "points", static_cast<std::int64_t>(points));
  file.set_attribute("/samples/error_case", "labels",
                     std::string("0 none, 1 noise, 2 bad_init, 3 occlusion"));
  file.write("/rejected/sample_index", rejected_index, {rejected_index.size()});
  file.write("/rejected/reason", rejected_reason, {rejected_reason.size()});
  std::string reasons;
  for (int r = 1; r <= kRejectReasons; ++r) {
    reasons +=
        (r > 1 ? ", " : "") + std::to_string(r) + " " + to_string(static_cast<RejectReason>(r));
  }
  file.set_attribute("/rejected/reason", "labels", reasons);
}

SampleTable SampleTable::read(const H5File& file) {
  SampleTable t;
  t.points = static_cast<int>(file.int_attribute("/samples", "points"));
  if (t.points < 1) throw core::InputError(file.path(), "/samples has no valid 'points' attribute");
  const std::size_t n = file.shape("/samples/sample_index").at(0);
  for_each_column(t, [&](const char* name, auto& column, std::size_t per_sample) {
    using T = typename std::decay_t<decltype(column)>::value_type;
    const std::string path = "/samples/" + std::string(name);
    if constexpr (std::is_same_v<T, double>) {
      // Written since dataset version 3; older samples read with the column unknown (NaN).
      if (std::string(name) == "adds_hypothesis" && !file.exists(path)) {
        column.assign(n, std::numeric_limits<double>::quiet_NaN());
        return;
      }
    }
    std::vector<std::size_t> dims;
    column = file.read<T>(path, &dims);
    if (dims != dims_of(name, n, per_sample, t.points)) {
      throw core::InputError(
          file.path(), path + " has a shape that does not fit " + std::to_string(n) + " samples");
    }
    if (file.type(path) != type_name<T>()) {
      throw core::InputError(file.path(),
                             path + " is " + file.type(path) + ", expected " + type_name<T>());
    }
  });
  t.rejected_index = file.read<std::uint64_t>("/rejected/sample_index");
  t.rejected_reason = file.read<std::int8_t>("/rejected/reason");
  if (t.rejected_index.size() != t.rejected_reason.size()) {
    throw core::InputError(file.path(),
                           "/rejected/sample_index and /rejected/reason differ in length");
  }
  return t;
}

}  // namespace posetriage::experiments::dataset
