#include "core/io/mesh_io.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <functional>

#include "core/error.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/obj_format.hpp"
#include "core/io/ply_format.hpp"

namespace posetriage::core::io {

namespace {

// The problems a mesh of any format must not have.
geometry::TriangleMesh checked(geometry::TriangleMesh mesh, const std::string& path) {
  if (mesh.triangles.empty()) throw InputError(path, "mesh has no faces (triangles)");
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) throw InputError(path, "mesh has a NaN or infinite vertex");
  }
  if (!(mesh.area() > 0.0)) throw InputError(path, "mesh has zero surface area");
  return mesh;
}

// Formats without a reader of ours go through assimp.
geometry::TriangleMesh load_with_assimp(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  // Assimp refuses some files without any surface outright; that is the same problem.
  if (scene == nullptr &&
      std::string(importer.GetErrorString()).find("No meshes") != std::string::npos) {
    throw InputError(path, "mesh has no faces (triangles)");
  }
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(path, std::string("cannot read mesh: ") + importer.GetErrorString());
  }

  // Merge every mesh of every node, applying the node transforms down the hierarchy.
  geometry::TriangleMesh mesh;
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node,
                                                                     const aiMatrix4x4& parent) {
    const aiMatrix4x4 T = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* part = scene->mMeshes[node->mMeshes[m]];
      const int offset = static_cast<int>(mesh.vertices.size());
      for (unsigned v = 0; v < part->mNumVertices; ++v) {
        const aiVector3D p = T * part->mVertices[v];
        mesh.vertices.emplace_back(p.x, p.y, p.z);
      }
      for (unsigned f = 0; f < part->mNumFaces; ++f) {
        const aiFace& face = part->mFaces[f];
        if (face.mNumIndices != 3) continue;
        mesh.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                    offset + static_cast<int>(face.mIndices[1]),
                                    offset + static_cast<int>(face.mIndices[2]));
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  return mesh;
}

}  // namespace

geometry::TriangleMesh load_mesh(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such mesh file");
  // PLY and OBJ through the project's strict readers (assimp's crash on malformed indices).
  const std::string ext = lowercase_extension(path);
  if (ext == ".ply") {
    PlyContents ply = read_ply(path);
    return checked(geometry::TriangleMesh{std::move(ply.vertices), std::move(ply.triangles)}, path);
  }
  if (ext == ".obj") return checked(read_obj(path).mesh, path);
  return checked(load_with_assimp(path), path);
}

}  // namespace posetriage::core::io
