#pragma once

// A strict reader of the PLY format (ASCII, binary little- and big-endian): every declared count
// is checked against the bytes the file holds before anything is allocated, and every face index
// against the vertex count, so a malformed or hostile file is an InputError, never a crash.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace posetriage::core::io {

/// What a PLY file holds of interest here: vertex positions (any numeric type, rounded to single
/// precision, non-finite values kept) and the faces, triangulated as fans. Other elements and
/// properties are skipped.
struct PlyContents {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  long long declared_faces = 0;  ///< faces the header declares (before triangulation)
};

/// Parses the bytes of a PLY file; `name` (a path) is named in every error. Throws InputError.
PlyContents parse_ply(const std::string& bytes, const std::string& name);

/// Reads and parses a PLY file. Throws InputError naming the file.
PlyContents read_ply(const std::string& path);

/// The number of faces the header of the PLY file at `path` declares (0 for a point cloud).
/// Throws InputError if the file is missing or its header is malformed.
long long ply_declared_faces(const std::string& path);

/// Reads a whole file into memory; throws InputError naming it if it cannot be read.
std::string read_file_bytes(const std::string& path);

}  // namespace posetriage::core::io
