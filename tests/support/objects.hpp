#pragma once

// Built-in objects the simulation tests place, with the catalog's sizes and masses.

#include <Eigen/Core>

#include "scenes/object_spec.hpp"

namespace posetriage::testing {

/// The built-in cracker box (0.060 x 0.158 x 0.210 m, 411 g).
inline scenes::ObjectSpec cracker_box() {
  scenes::ObjectSpec box;
  box.name = "cracker_box";
  box.shape = scenes::ShapeKind::box;
  box.size = Eigen::Vector3d(0.060, 0.158, 0.210);
  box.mass = 0.411;
  return box;
}

/// A catalog of the cracker box alone.
inline scenes::ObjectCatalog cracker_box_catalog() { return {{cracker_box()}}; }

}  // namespace posetriage::testing
