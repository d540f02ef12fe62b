#pragma once
// BodyInspector: edits the selected body of a SceneDocument — name, shape size (box) or scale (mesh), its
// convex parts (add, remove; a compound body's chosen part's size or scale and position in the body frame),
// pose (position in m, roll/pitch/yaw in degrees), mass or density, material, the scene's default friction,
// fixed, colour; it shows the body's mass properties (of the union of its parts). Every keystroke is validated by the
// core's scene loader (app::validateScene); an invalid value shows the diagnostic in "inspectorMessage" and is never
// applied. Valid edits are pushed on the undo stack when a field is committed (Return or focus out).
#include <QMap>
#include <QWidget>

#include "poise/scene/scene_spec.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QUndoStack;

namespace poise::app {
class SceneDocument;
}

namespace poise::gui {

class BodyInspector : public QWidget {
  Q_OBJECT

 public:
  BodyInspector(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent = nullptr);

  int bodyIndex() const { return index_; }
  /// The message shown under the fields (a diagnostic when the input is refused, else empty).
  QString message() const;
  /// Whether the fields as typed form a valid body.
  bool inputValid() const { return valid_; }

 public Q_SLOTS:
  /// Inspect body `index` of the document's scene (-1: none).
  void setBodyIndex(int index);
  /// Re-read the fields from the document (after it changed).
  void refresh();

 private:
  QLineEdit* addNumber(const char* objectName);
  QWidget* numberRow(QLineEdit** edits, const char* const names[3]);
  QWidget* createMassRow();
  QWidget* createPartsRow();
  void addPart();
  void removePart();
  void refreshParts(const BodySpec& body);
  void showMassProperties(const BodySpec& body);
  void chooseColour();
  /// Parse the fields into a scene with the edited body; false (and `error`) if a number does not parse.
  bool candidate(SceneSpec& scene, QString& error) const;
  void validate();
  void commit();
  void setText(QLineEdit* edit, const QString& text);
  bool changed(const QLineEdit* edit) const;

  app::SceneDocument* document_;
  QUndoStack* undo_;
  int index_ = -1;
  bool valid_ = true;
  bool refreshing_ = false;
  QMap<const QLineEdit*, QString> shown_;  // text last set from the document, to keep untouched values exact

  QLineEdit* name_;
  QLabel* shape_;
  QComboBox* part_;
  QPushButton* addPart_;
  QPushButton* removePart_;
  int selectedPart_ = 0;  // the compound body's part the size and part-position fields edit
  QLabel* sizeLabel_;
  QLineEdit* size_[3];
  QLineEdit* partPosition_[3];
  QLabel* massProperties_;
  QLineEdit* position_[3];
  QLineEdit* rpy_[3];
  QComboBox* massKind_;
  QLineEdit* mass_;
  QLineEdit* material_;
  QLineEdit* friction_;
  QCheckBox* fixed_;
  QPushButton* color_;
  QLabel* message_;
};

}  // namespace poise::gui
