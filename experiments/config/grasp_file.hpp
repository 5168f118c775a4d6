#pragma once

// Grasp files: an object's grasps written by hand or by `posetriage grasps`, named by a catalog
// entry (`grasps: FILE`). YAML:
//
//   object: ycb_hammer           # the catalog name the grasps are for (checked when present)
//   mode: replace                # replace: these grasps alone; first: ahead of the sampled set
//   grasps:                      # best first
//     - translation: [x, y, z]   # m, the TCP in the object frame
//       rotation_xyzw: [x, y, z, w]  # the TCP's axes: z along the approach, y across the jaws
//       approach: [x, y, z]      # optional: the approach direction, must be the TCP's z
//       width: 0.045             # m across the jaws where they close on the object
//       robustness: 1.0          # optional: fraction of the physics trials it held in

#include <string>
#include <vector>

#include "scenes/object_spec.hpp"

namespace posetriage::experiments::config {

/// The contents of a grasp file.
struct GraspFile {
  std::string object;  ///< "" if the file does not say
  bool replace = true;
  std::vector<scenes::AnnotatedGrasp> grasps;
};

/// Reads a grasp file. A missing file, an unknown key, a pose that is not finite or not a
/// rotation, an approach that is not the TCP's z, a width not in (0, 0.3] m or no grasps at all
/// is one core::InputError naming the file.
GraspFile read_grasp_file(const std::string& path);

/// Reads `path` into `object` (grasp_file, grasps, grasps_replace); throws core::InputError
/// naming the file if it is bad or made for another object.
void attach_grasp_file(const std::string& path, scenes::ObjectSpec& object);

/// Writes a grasp file (the format above, every key commented).
void write_grasp_file(const std::string& path, const std::string& object, bool replace,
                      const std::vector<scenes::AnnotatedGrasp>& grasps);

}  // namespace posetriage::experiments::config
