#pragma once
// Export of a scene (and a placed object) to simulator formats: MuJoCo's MJCF and ROS's URDF. Every body
// keeps Poise's geometry (boxes as primitives, meshes as the convex hull statics uses, written as binary
// STL beside the document), its mass, centre of mass and inertia, and its pose; fixed bodies are static.
// Nothing here needs MuJoCo: the text is written directly (simulate.h loads it).
#include <string>
#include <vector>

#include "poise/geometry/geometry.h"
#include "poise/scene/scene_spec.h"

namespace poise::sim {

enum class ExportFormat { Mjcf, Urdf };

/// "mjcf" / "urdf"; anything else is std::invalid_argument naming the value and the choices
ExportFormat exportFormatFromName(const std::string& name);

/// MuJoCo settings written into the MJCF's <option> (documented in docs/simulation.md).
struct MujocoSettings {
  double timestep = 0.001;    ///< s
  double impratio = 10;       ///< friction-to-normal impedance ratio: stiff static friction
  int iterations = 200;       ///< Newton solver iterations per step
  double tolerance = 1e-10;   ///< solver tolerance
  int noslipIterations = 20;  ///< post-solve pass that removes the soft model's creep under friction
  double spin = 0;            ///< torsional friction per contact (Poise's contacts have none; area does it)
  /// contact stiffness: solref's time constant (s; 0: 4 time steps, the stiffest MuJoCo integrates stably)
  /// and solimp's impedance; stiffer than MuJoCo's defaults so that a heavy body on a light one does not sink
  double contactTimeConstant = 0;
  double impedanceLow = 0.99, impedanceHigh = 0.999, impedanceWidth = 0.001;
  double timeConstant() const { return contactTimeConstant > 0 ? contactTimeConstant : 4 * timestep; }
};

/// One file of an export besides the document (a mesh), path relative to the document's folder.
struct ExportedFile {
  std::string relativePath;
  std::string content;
};

struct Export {
  std::string document;             ///< the MJCF or URDF text
  std::vector<ExportedFile> files;  ///< mesh assets
};

/// The scene with `object` appended as its last, movable body at X_WO; its mesh path is made to resolve
/// from the scene's folder, and a name already taken gets a suffix ("cube" -> "cube_2").
SceneSpec withPlacedObject(const SceneSpec& scene, const BodySpec& object, const std::string& objectBaseDirectory,
                           const Pose& X_WO);

/// Exports every body of `scene`. Mesh files are named "<meshFolder>/<body>.stl". Throws InputError when a
/// mesh cannot be read, std::invalid_argument when a movable body has no mass (nothing to simulate).
Export exportScene(const SceneSpec& scene, ExportFormat format, const std::string& meshFolder,
                   const MujocoSettings& settings = {});

/// The mesh folder used for a document at `path`: "<stem>_meshes" ("shelf.xml" -> "shelf_meshes").
std::string meshFolderFor(const std::string& path);

/// Writes the document to `path` and its files beside it, each atomically (temporary name, then rename).
void writeExport(const Export& e, const std::string& path);

/// Binary STL of a triangle mesh (80-byte header, little-endian floats).
std::string binaryStl(const TriangleMesh& mesh, const std::string& header);

}  // namespace poise::sim
