#include "experiments/training/split.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "core/error.hpp"

namespace posetriage::experiments::training {

Split split_samples(const std::vector<std::string>& object, const std::vector<int>& dataset,
                    const std::vector<std::uint64_t>& sample_index,
                    const std::vector<std::int64_t>& rows, double validation, double test,
                    const std::vector<std::string>& unseen_objects, std::uint64_t seed) {
  const std::set<std::string> unseen(unseen_objects.begin(), unseen_objects.end());
  for (const std::string& name : unseen) {
    if (std::find(object.begin(), object.end(), name) == object.end()) {
      throw core::InputError("split.unseen_objects", "'" + name + "' has no sample in the data");
    }
  }
  Split s;
  std::vector<std::int64_t> seen;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    (unseen.count(object[static_cast<std::size_t>(rows[k])]) ? s.unseen : seen)
        .push_back(static_cast<std::int64_t>(k));
  }
  // Ordered by (dataset, sample index) so that the split does not depend on sharding.
  std::sort(seen.begin(), seen.end(), [&](std::int64_t a, std::int64_t b) {
    const auto ra = static_cast<std::size_t>(rows[static_cast<std::size_t>(a)]);
    const auto rb = static_cast<std::size_t>(rows[static_cast<std::size_t>(b)]);
    return std::tie(dataset[ra], sample_index[ra]) < std::tie(dataset[rb], sample_index[rb]);
  });
  std::mt19937_64 rng(seed);
  std::shuffle(seen.begin(), seen.end(), rng);
  const auto n_val =
      static_cast<std::size_t>(std::lround(validation * static_cast<double>(seen.size())));
  const auto n_test =
      static_cast<std::size_t>(std::lround(test * static_cast<double>(seen.size())));
  s.validation.assign(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(n_val));
  s.test.assign(seen.begin() + static_cast<std::ptrdiff_t>(n_val),
                seen.begin() + static_cast<std::ptrdiff_t>(n_val + n_test));
  s.train.assign(seen.begin() + static_cast<std::ptrdiff_t>(n_val + n_test), seen.end());
  if (s.train.size() < 2 || s.validation.empty()) {
    throw core::InputError("--data",
                           "too few labelled samples of seen objects to train and validate (" +
                               std::to_string(seen.size()) + ")");
  }
  return s;
}

}  // namespace posetriage::experiments::training
