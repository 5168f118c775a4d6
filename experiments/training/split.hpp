#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace posetriage::experiments::training {

/// Positions (into the caller's list of labelled rows) of each evaluation set.
struct Split {
  std::vector<std::int64_t> train, validation, test, unseen;
};

/// Splits labelled rows by object and by sample: rows of `unseen_objects` form `unseen`; the
/// rest, ordered by (dataset, sample index) so that the split does not depend on sharding and
/// shuffled with `seed`, gives `validation` and `test` shares and trains on what is left.
/// `object`, `dataset` and `sample_index` are per sample; `rows` index them. Throws
/// core::InputError if an unseen object has no sample or too few seen rows remain.
Split split_samples(const std::vector<std::string>& object, const std::vector<int>& dataset,
                    const std::vector<std::uint64_t>& sample_index,
                    const std::vector<std::int64_t>& rows, double validation, double test,
                    const std::vector<std::string>& unseen_objects, std::uint64_t seed);

}  // namespace posetriage::experiments::training
