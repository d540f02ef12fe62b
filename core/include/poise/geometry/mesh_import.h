#pragma once
// Triangle meshes from files (assimp: OBJ, STL, PLY, glTF/GLB, DAE, OFF, 3DS and more).
#include <optional>
#include <string>
#include <vector>

#include "poise/base/diagnostics.h"
#include "poise/geometry/geometry.h"

namespace poise {

/// Result of importing a mesh: the merged triangles of every mesh in the file (node transforms applied).
struct MeshImport {
  TriangleMesh mesh;
  bool closed = false;  ///< watertight and manifold
  /// each mesh of the file on its own (node transforms applied), as vertex lists: a file of several meshes is
  /// a body's convex decomposition, one part per mesh
  std::vector<std::vector<Eigen::Vector3d>> meshVertices;
};

/// Import a mesh file. Errors (unreadable, unsupported, empty, degenerate = no volume) go to `diag`
/// with `diagFile`/`diagPath` as location; an open (non-closed) mesh gives a warning only.
/// Returns std::nullopt on error.
std::optional<MeshImport> importMesh(const std::string& path, Diagnostics& diag, const std::string& diagFile = {},
                                     const std::string& diagPath = {});

}  // namespace poise
