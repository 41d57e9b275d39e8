// Mesh files through assimp (Debian's libassimp-dev): one library reads binary and ASCII STL,
// OBJ and COLLADA, the three formats robot descriptions ship; MoveIt and RViz read URDF meshes
// with it too, so a mesh looks here as it looks there.
#include "simpnet/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "simpnet/shape.h"

namespace simpnet {
namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

/// Appends the triangles of `node` and its children, each posed by the composed node transforms.
void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
             TriangleMesh& out, const std::string& where) {
  const Eigen::Matrix4d pose = parent * to_eigen(node.mTransformation);
  for (unsigned int k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    const int first = static_cast<int>(out.vertices.size());
    if (out.vertices.size() + mesh.mNumVertices > static_cast<std::size_t>(kMaxMeshTriangles))
      throw std::invalid_argument(where + "has more than " + std::to_string(kMaxMeshTriangles) +
                                  " vertices");
    for (unsigned int v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      out.vertices.push_back((pose * Eigen::Vector4d(p.x, p.y, p.z, 1)).head<3>());
    }
    for (unsigned int f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines (Triangulate split the polygons)
      if (out.triangles.size() >= static_cast<std::size_t>(kMaxMeshTriangles))
        throw std::invalid_argument(where + "has more than " + std::to_string(kMaxMeshTriangles) +
                                    " triangles");
      std::array<int, 3> t{};
      for (int i = 0; i < 3; ++i) {
        if (face.mIndices[i] >= mesh.mNumVertices)
          throw std::invalid_argument(where + "has a face indexing a vertex that does not exist");
        t[i] = first + static_cast<int>(face.mIndices[i]);
      }
      out.triangles.push_back(t);
    }
  }
  for (unsigned int c = 0; c < node.mNumChildren; ++c)
    collect(scene, *node.mChildren[c], pose, out, where);
}

}  // namespace

std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, const Eigen::Vector3d& scale,
                                              const std::string& context) {
  const std::string where = context + "mesh file '" + path + "' ";
  if (!scale.allFinite() || (scale.array() == 0).any() || scale.cwiseAbs().maxCoeff() > kMaxExtent)
    throw std::invalid_argument(where + "has a scale that is zero, non-finite or beyond 1e6");
  if (!std::ifstream(path, std::ios::binary))
    throw std::invalid_argument(where + "cannot be opened (no such file, or not readable)");
  Assimp::Importer importer;
  // A URDF's meshes are z-up whatever a COLLADA file declares (ROS's convention; RViz and
  // MoveIt ignore the up-axis too); its <unit> is kept.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Only positions matter: drop normals, colours, texture coordinates before processing.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS |
                                  aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                  aiComponent_TEXTURES | aiComponent_LIGHTS |
                                  aiComponent_CAMERAS | aiComponent_MATERIALS);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    // assimp's message may quote the whole file: keep its start.
    std::string reason = importer.GetErrorString();
    if (reason.size() > 200) reason = reason.substr(0, 200) + "...";
    throw std::invalid_argument(where + "could not be read as a mesh (STL, OBJ or DAE): " + reason);
  }
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->file = path;
  mesh->scale = scale;
  collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), *mesh, where);
  if (mesh->triangles.empty()) throw std::invalid_argument(where + "has no triangles");
  for (auto& v : mesh->vertices) {
    v = v.cwiseProduct(scale);
    if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxExtent)
      throw std::invalid_argument(where + "has a vertex that is not finite or beyond 1e6 m");
  }
  return mesh;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> mesh_bounds(const TriangleMesh& mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& t : mesh.triangles)
    for (int i : t) lo = lo.cwiseMin(mesh.vertices[i]), hi = hi.cwiseMax(mesh.vertices[i]);
  return {lo, hi};
}

}  // namespace simpnet
