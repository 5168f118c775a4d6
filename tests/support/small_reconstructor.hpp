#pragma once

// A reconstructor architecture small enough to build and run in a unit test (untrained: tests
// of the code around the network, not of what it learns).

#include "core/learning/network.hpp"

namespace posetriage::testing {

inline core::learning::Architecture small_reconstructor() {
  core::learning::Architecture a;
  a.name = "reconstructor";
  a.groups = 16;
  a.group_size = 8;
  a.width = 32;
  a.depth = 1;
  a.decoder_depth = 1;
  a.heads = 2;
  a.knn = 6;
  a.proxies = 8;
  a.propagation = 3;
  a.drop_path = 0.0;
  return a;
}

}  // namespace posetriage::testing
