#include "experiments/training/curriculum.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace posetriage::experiments::training {

std::vector<double> curriculum_weights(int epoch,
                                       const std::vector<config::CurriculumPoint>& points,
                                       const std::vector<std::vector<std::int64_t>>& by_dataset) {
  if (points.empty() || points.front().weights.size() != by_dataset.size()) {
    throw core::InputError("training.curriculum", "one weight per --data folder (" +
                                                      std::to_string(by_dataset.size()) + ")");
  }
  std::vector<double> w = points.front().weights;
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    if (epoch >= points[k].epoch && epoch < points[k + 1].epoch) {
      const double t =
          static_cast<double>(epoch - points[k].epoch) / (points[k + 1].epoch - points[k].epoch);
      for (std::size_t d = 0; d < w.size(); ++d)
        w[d] = (1 - t) * points[k].weights[d] + t * points[k + 1].weights[d];
    }
  }
  if (epoch >= points.back().epoch) w = points.back().weights;
  for (std::size_t d = 0; d < w.size(); ++d) {
    if (by_dataset[d].empty()) w[d] = 0.0;
  }
  if (std::all_of(w.begin(), w.end(), [](double v) { return v <= 0.0; })) {
    throw core::InputError(
        "training.curriculum",
        "epoch " + std::to_string(epoch) + " gives no folder with training examples a weight");
  }
  return w;
}

std::vector<std::int64_t> curriculum_rows(int epoch, std::mt19937_64& rng,
                                          const std::vector<config::CurriculumPoint>& curriculum,
                                          int epoch_size,
                                          const std::vector<std::vector<std::int64_t>>& by_dataset,
                                          std::size_t total) {
  const std::vector<double> w = curriculum_weights(epoch, curriculum, by_dataset);
  std::discrete_distribution<std::size_t> pick(w.begin(), w.end());
  const std::size_t n = epoch_size > 0 ? static_cast<std::size_t>(epoch_size) : total;
  std::vector<std::int64_t> rows;
  rows.reserve(n);
  std::vector<std::vector<std::int64_t>> pools = by_dataset;
  std::vector<std::size_t> next(pools.size(), 0);
  for (auto& pool : pools) std::shuffle(pool.begin(), pool.end(), rng);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t d = pick(rng);
    if (next[d] == pools[d].size()) {  // a folder used up: start it again in a new order
      std::shuffle(pools[d].begin(), pools[d].end(), rng);
      next[d] = 0;
    }
    rows.push_back(pools[d][next[d]++]);
  }
  return rows;
}

}  // namespace posetriage::experiments::training
