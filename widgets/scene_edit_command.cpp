#include "scene_edit_command.h"

#include <QUndoStack>

#include "scene_document.h"

namespace poise::gui {

SceneEditCommand::SceneEditCommand(app::SceneDocument* document, SceneSpec before, SceneSpec after, const QString& text,
                                   int mergeKey)
    : QUndoCommand(text),
      document_(document),
      before_(std::move(before)),
      after_(std::move(after)),
      mergeKey_(mergeKey) {}

void SceneEditCommand::redo() { document_->setScene(after_); }

void SceneEditCommand::undo() { document_->setScene(before_); }

bool SceneEditCommand::mergeWith(const QUndoCommand* other) {
  if (other->id() != id() || id() < 0) return false;
  after_ = static_cast<const SceneEditCommand*>(other)->after_;
  return true;
}

bool pushSceneEdit(QUndoStack* stack, app::SceneDocument* document, SceneSpec after, const QString& text,
                   int mergeKey) {
  // keep the folder meshes resolve against (not part of the saved content)
  after.baseDirectory = document->scene().baseDirectory;
  if (after == document->scene()) return false;
  stack->push(new SceneEditCommand(document, document->scene(), std::move(after), text, mergeKey));
  return true;
}

}  // namespace poise::gui
