#pragma once
// SceneEditCommand: one undoable edit of a SceneDocument — the scene before and after an edit made by the
// pure functions of app/scene_edits.h. redo()/undo() only hand one of the two to the document.
#include <QString>
#include <QUndoCommand>

#include "poise/scene/scene_spec.h"

class QUndoStack;

namespace poise::app {
class SceneDocument;
}

namespace poise::gui {

class SceneEditCommand : public QUndoCommand {
 public:
  /// `mergeKey` >= 0: consecutive commands with the same key merge into one (e.g. dragging, a spin box).
  SceneEditCommand(app::SceneDocument* document, SceneSpec before, SceneSpec after, const QString& text,
                   int mergeKey = -1);
  void redo() override;
  void undo() override;
  int id() const override { return mergeKey_; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  app::SceneDocument* document_;
  SceneSpec before_, after_;
  int mergeKey_;
};

/// Merge keys for edits that come in streams.
enum SceneEditMerge { MergeObjectPose = 1, MergeBodyDrag = 2, MergeDenoisingStep = 3 };

/// Push the edit `after` of the document's current scene onto `stack` (applied at once). Nothing happens
/// when `after` equals the current scene; returns whether a command was pushed.
bool pushSceneEdit(QUndoStack* stack, app::SceneDocument* document, SceneSpec after, const QString& text,
                   int mergeKey = -1);

}  // namespace poise::gui
