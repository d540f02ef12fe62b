#pragma once
// Scene edits as pure functions on SceneSpec: each returns the edited copy, the input stays as it was.
// The workbench's undo commands store the scene before and after one of these; the CLI may use them too.
// Validation goes through the core's own loader (poise/scene/scene_io.h), so the GUI refuses exactly what a
// scene file would be refused for, with the same diagnostic text.
#include <string>

#include "poise/base/diagnostics.h"
#include "poise/scene/scene_spec.h"

namespace poise::app {

/// `base` if no body (nor the object) of `scene` has that name, else "base 2", "base 3", ...
std::string uniqueBodyName(const SceneSpec& scene, const std::string& base);

/// A 0.5 m movable box (density 500 kg/m^3) resting on the top of the scene's highest body near the origin.
BodySpec makeDefaultBox(const SceneSpec& scene);
/// A movable mesh body for `meshFile` (stored relative to the scene's folder when possible), density 500.
BodySpec makeMeshBody(const SceneSpec& scene, const std::string& meshFile);

SceneSpec withBodyAdded(SceneSpec scene, BodySpec body);
/// Copy of body `index`, renamed, moved by `offset` (m). Throws std::out_of_range for a bad index.
SceneSpec withBodyDuplicated(SceneSpec scene, int index, const Eigen::Vector3d& offset);
SceneSpec withBodyRemoved(SceneSpec scene, int index);
SceneSpec withBodyReplaced(SceneSpec scene, int index, BodySpec body);
SceneSpec withBodyPose(SceneSpec scene, int index, const Pose& X_WB);
/// Body `index` with one more convex part: a 0.3 m box centred on the top of its outline (in its own frame),
/// touching it. A box or mesh body becomes a compound one whose first part is its shape. Throws
/// std::out_of_range for a bad index.
SceneSpec withPartAdded(SceneSpec scene, int index);
/// Body `index` without part `part` of its compound shape; with one part left, the body becomes that part
/// (a box or mesh, its pose folded into the body's). Throws std::out_of_range for a bad index or part.
SceneSpec withPartRemoved(SceneSpec scene, int index, int part);
/// The object to place (scene.object): set, moved, or removed (nullopt).
SceneSpec withObject(SceneSpec scene, std::optional<BodySpec> object);
/// Where a newly loaded object goes: above the middle of the movable bodies (all bodies if none), its
/// lowest point a tenth of its height above the scene's highest point, in its own orientation. Mesh paths
/// of `object` resolve against the scene's folder (as withObject keeps them).
Pose poseAboveScene(const SceneSpec& scene, const BodySpec& object);
SceneSpec withObjectPose(SceneSpec scene, const Pose& X_WO);

/// Every problem the scene loader finds in `scene` (serialised and re-read, mesh files not imported).
/// Paths are JSON Pointers ("/bodies/2/mass"); `file` names the source in the messages.
Diagnostics validateScene(const SceneSpec& scene, const std::string& file = "scene");

/// Snap each coordinate of `p` to the nearest multiple of `step` (step <= 0: unchanged).
Eigen::Vector3d snapToGrid(const Eigen::Vector3d& p, double step);

}  // namespace poise::app

namespace poise::app {
/// Lower (or raise) body `index` so that its bottom rests on the highest surface below its centre
/// (bounding boxes of the other bodies; z = 0 if there is none). Returns the scene unchanged when the
/// geometry cannot be built.
SceneSpec withBodyDropped(SceneSpec scene, int index);
/// The object to place moved straight down (or up out of a body it is in) until it rests on the first
/// body below, exactly on the convex shapes (poise/placement/settle.h, without levelling); unchanged when nothing is
/// below or the geometry cannot be built.
SceneSpec withObjectDropped(SceneSpec scene);
}  // namespace poise::app
