#include "poise/mesh_import.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "poise/convex_hull.h"
#include "poise/limits.h"

namespace poise {
namespace {

Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

std::string number(float v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

struct VertexKey {
  double x, y, z;
  bool operator<(const VertexKey& o) const {
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    return z < o.z;
  }
};

// collect the triangles of every mesh under `node`, welding identical positions across meshes
// (the first non-finite vertex goes to `bad`, as text: NaN breaks the weld's ordering, and the hull then
// dropped or merged vertices silently)
void collect(const aiScene* scene, const aiNode* node, const Eigen::Matrix4d& parent, TriangleMesh& out,
             std::map<VertexKey, int>& weld, std::string& bad) {
  const Eigen::Matrix4d X = parent * toEigen(node->mTransformation);
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    std::vector<int> index(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& a = mesh->mVertices[v];
      if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z)) {
        if (bad.empty()) {
          bad = "(" + number(a.x) + ", " + number(a.y) + ", " + number(a.z) + ")";  // the importer renumbers vertices
        }
        index[v] = 0;
        continue;
      }
      const Eigen::Vector3d p = (X * Eigen::Vector4d(a.x, a.y, a.z, 1.0)).head<3>();
      auto [it, inserted] = weld.emplace(VertexKey{p.x(), p.y(), p.z()}, static_cast<int>(out.vertices.size()));
      if (inserted) out.vertices.push_back(p);
      index[v] = it->second;
    }
    const bool flips = X.topLeftCorner<3, 3>().determinant() < 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      std::array<int, 3> t{index[face.mIndices[0]], index[face.mIndices[1]], index[face.mIndices[2]]};
      if (flips) std::swap(t[1], t[2]);
      out.triangles.push_back(t);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], X, out, weld, bad);
}

}  // namespace

std::optional<MeshImport> importMesh(const std::string& path, Diagnostics& diag, const std::string& diagFile,
                                     const std::string& diagPath) {
  const std::string where = diagFile.empty() ? path : diagFile;
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) {
      diag.error(where, diagPath, "cannot read mesh file \"" + path + "\": " + std::strerror(errno) +
                                      ". Check the path (relative paths start at the scene file's folder).");
      return std::nullopt;
    }
    // assimp's PLY reader never returns on a header cut before end_header (found by fuzzing)
    std::string head(4096, '\0');
    probe.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(probe.gcount()));
    if (head.compare(0, 3, "ply") == 0 && head.find("end_header") == std::string::npos) {
      diag.error(where, diagPath, "mesh file \"" + path + "\" is not a readable PLY file: no end_header line in "
                                      "its first 4096 bytes");
      return std::nullopt;
    }
  }
  Assimp::Importer importer;
  // coordinates are used as written (Poise is z up): no Y-up conversion of COLLADA files
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      // ValidateDataStructure first: assimp rejects a broken scene instead of aborting in a later step
      path, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode) {
    diag.error(where, diagPath, "cannot import mesh file \"" + path + "\": " + importer.GetErrorString() +
                                    ". Supported: OBJ, STL, PLY, glTF/GLB, DAE, OFF, 3DS and other assimp formats.");
    return std::nullopt;
  }
  std::size_t vertices = 0, triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    vertices += scene->mMeshes[m]->mNumVertices;
    triangles += scene->mMeshes[m]->mNumFaces;
  }
  const InputLimits& limits = inputLimits();
  if (vertices > limits.meshVertices || triangles > limits.meshTriangles) {
    const bool v = vertices > limits.meshVertices;
    diag.error(where, diagPath, "mesh file \"" + path + "\": " +
                                    (v ? aboveLimit(vertices, limits.meshVertices, raisedInputLimits().meshVertices, "vertices")
                                       : aboveLimit(triangles, limits.meshTriangles, raisedInputLimits().meshTriangles,
                                                    "triangles")) +
                                    " (or simplify the mesh: contacts use its convex hull)");
    return std::nullopt;
  }
  MeshImport result;
  std::map<VertexKey, int> weld;
  std::string bad;
  collect(scene, scene->mRootNode, Eigen::Matrix4d::Identity(), result.mesh, weld, bad);
  if (!bad.empty()) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" has a vertex " + bad +
                                    " that is not three finite numbers; fix the file (coordinates in m)");
    return std::nullopt;
  }
  if (result.mesh.triangles.empty()) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" contains no triangles; a body needs a surface");
    return std::nullopt;
  }
  try {
    convexHull(result.mesh.vertices);
  } catch (const std::invalid_argument&) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" is degenerate: its " +
                                    std::to_string(result.mesh.vertices.size()) +
                                    " vertices span no volume (flat or collinear)");
    return std::nullopt;
  }
  const MeshTopology topo = analyseTopology(result.mesh);
  result.closed = topo.closed() && result.mesh.signedVolume() != 0;
  if (!topo.closed()) {
    diag.warning(where, diagPath, "mesh \"" + path + "\" is not closed (" + std::to_string(topo.boundaryEdges) +
                                      " open edges, " + std::to_string(topo.nonManifoldEdges) +
                                      " non-manifold edges); its convex hull gives the mass properties");
  } else if (result.mesh.signedVolume() < 0) {
    for (auto& t : result.mesh.triangles) std::swap(t[1], t[2]);
    diag.warning(where, diagPath, "mesh \"" + path + "\" has inward-facing triangles; flipped to face outward");
  }
  return result;
}

}  // namespace poise
