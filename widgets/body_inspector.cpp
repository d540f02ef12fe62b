#include "body_inspector.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QPushButton>
#include <QRegularExpression>
#include <QUndoStack>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "poise/geometry/geometry.h"
#include "poise/scene/body_geometry.h"
#include "scene_document.h"
#include "scene_edit_command.h"
#include "scene_edits.h"

namespace poise::gui {

namespace {

// a loader message as the inspector shows it: about the body by its name and the field by its key
// ("top: mass: must be > 0 kg, got -3"), not the file and the JSON path the loader reports
QString inspectorText(const Diagnostic& d, const SceneSpec& scene) {
  static const QRegularExpression bodyPath(QStringLiteral("^/bodies/(\\d+)(?:/(.*))?$"));
  QString where = QString::fromStdString(d.path);
  const QRegularExpressionMatch m = bodyPath.match(where);
  if (m.hasMatch()) {
    const auto body = m.captured(1).toULongLong();
    const QString name = body < scene.bodies.size() ? QString::fromStdString(scene.bodies[body].name)
                                                    : QStringLiteral("body %1").arg(body);
    QString field = m.captured(2);
    where = field.isEmpty() ? name : name + QStringLiteral(": ") + field.replace('/', ' ');
  } else if (where.startsWith(QStringLiteral("/settings/"))) {
    where = where.mid(10).replace('_', ' ');
  }
  return (where.isEmpty() ? QString() : where + QStringLiteral(": ")) + QString::fromStdString(d.message);
}

QString number(double v) { return QString::number(v, 'g', 10); }

const char* const kInvalidStyle = "QLineEdit { border: 1px solid #c62828; background: #fdecea; }";

QColor toQColor(const Eigen::Vector3d& c) {
  return QColor::fromRgbF(static_cast<float>(std::clamp(c.x(), 0.0, 1.0)),
                          static_cast<float>(std::clamp(c.y(), 0.0, 1.0)),
                          static_cast<float>(std::clamp(c.z(), 0.0, 1.0)));
}

}  // namespace

BodyInspector::BodyInspector(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent)
    : QWidget(parent), document_(document), undo_(undoStack) {
  setObjectName(QStringLiteral("bodyInspector"));
  auto* form = new QFormLayout(this);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);

  name_ = new QLineEdit(this);
  name_->setObjectName(QStringLiteral("inspectorName"));
  form->addRow(tr("Name"), name_);
  connect(name_, &QLineEdit::textEdited, this, &BodyInspector::validate);
  connect(name_, &QLineEdit::editingFinished, this, &BodyInspector::commit);

  shape_ = new QLabel(this);
  shape_->setObjectName(QStringLiteral("inspectorShape"));
  form->addRow(tr("Shape"), shape_);

  form->addRow(tr("Parts"), createPartsRow());

  static const char* const sizeNames[3] = {"inspectorSizeX", "inspectorSizeY", "inspectorSizeZ"};
  static const char* const partNames[3] = {"inspectorPartX", "inspectorPartY", "inspectorPartZ"};
  static const char* const positionNames[3] = {"inspectorPosX", "inspectorPosY", "inspectorPosZ"};
  static const char* const rpyNames[3] = {"inspectorRoll", "inspectorPitch", "inspectorYaw"};
  sizeLabel_ = new QLabel(tr("Size (m)"), this);
  form->addRow(sizeLabel_, numberRow(size_, sizeNames));
  form->addRow(tr("Part at (m)"), numberRow(partPosition_, partNames));
  form->addRow(tr("Position x, y, z (m)"), numberRow(position_, positionNames));
  form->addRow(tr("Roll, pitch, yaw (°)"), numberRow(rpy_, rpyNames));

  form->addRow(tr("Mass"), createMassRow());
  massProperties_ = new QLabel(this);
  massProperties_->setObjectName(QStringLiteral("inspectorMassProperties"));
  massProperties_->setWordWrap(true);
  massProperties_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  form->addRow(tr("Mass properties"), massProperties_);

  material_ = new QLineEdit(this);
  material_->setObjectName(QStringLiteral("inspectorMaterial"));
  form->addRow(tr("Material"), material_);
  connect(material_, &QLineEdit::textEdited, this, &BodyInspector::validate);
  connect(material_, &QLineEdit::editingFinished, this, &BodyInspector::commit);
  friction_ = addNumber("inspectorFriction");
  friction_->setToolTip(tr("Scene default friction coefficient μ (pairs without their own value)"));
  form->addRow(tr("Default friction μ"), friction_);

  fixed_ = new QCheckBox(tr("Fixed (does not move)"), this);
  fixed_->setObjectName(QStringLiteral("inspectorFixed"));
  form->addRow(QString(), fixed_);
  connect(fixed_, &QCheckBox::clicked, this, [this] {
    validate();
    commit();
  });

  color_ = new QPushButton(this);
  color_->setObjectName(QStringLiteral("inspectorColor"));
  form->addRow(tr("Colour"), color_);
  connect(color_, &QPushButton::clicked, this, &BodyInspector::chooseColour);

  message_ = new QLabel(this);
  message_->setObjectName(QStringLiteral("inspectorMessage"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  message_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
  form->addRow(message_);

  connect(document_, &app::SceneDocument::changed, this, &BodyInspector::refresh);
  refresh();
}

// three number fields in a row (size, position, roll-pitch-yaw)
QWidget* BodyInspector::numberRow(QLineEdit** edits, const char* const names[3]) {
  auto* box = new QWidget(this);
  auto* layout = new QHBoxLayout(box);
  layout->setContentsMargins(0, 0, 0, 0);
  for (int i = 0; i < 3; ++i) {
    edits[i] = addNumber(names[i]);
    layout->addWidget(edits[i]);
  }
  return box;
}

// how the mass is given (mass, density or none) and its value
QWidget* BodyInspector::createMassRow() {
  massKind_ = new QComboBox(this);
  massKind_->setObjectName(QStringLiteral("inspectorMassKind"));
  massKind_->addItem(tr("Mass (kg)"));
  massKind_->addItem(tr("Density (kg/m³)"));
  massKind_->addItem(tr("None (fixed only)"));
  mass_ = addNumber("inspectorMass");
  auto* massRow = new QWidget(this);
  auto* massLayout = new QHBoxLayout(massRow);
  massLayout->setContentsMargins(0, 0, 0, 0);
  massLayout->addWidget(massKind_);
  massLayout->addWidget(mass_, 1);
  connect(massKind_, &QComboBox::activated, this, [this] {
    mass_->setEnabled(massKind_->currentIndex() != 2);
    validate();
    commit();
  });
  return massRow;
}

// which part of a compound body the part fields edit, and adding or removing a part (one undo step each)
QWidget* BodyInspector::createPartsRow() {
  part_ = new QComboBox(this);
  part_->setObjectName(QStringLiteral("inspectorPart"));
  addPart_ = new QPushButton(tr("Add"), this);
  addPart_->setObjectName(QStringLiteral("inspectorAddPart"));
  addPart_->setToolTip(tr("Add a 0.3 m box part on top of the body (a box or mesh body becomes a compound body)"));
  removePart_ = new QPushButton(tr("Remove"), this);
  removePart_->setObjectName(QStringLiteral("inspectorRemovePart"));
  removePart_->setToolTip(tr("Remove the chosen part (with one part left, the body becomes that part)"));
  // the chosen part above its two buttons, to fit the dock's width
  auto* row = new QWidget(this);
  auto* layout = new QVBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(part_);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(addPart_);
  buttons->addWidget(removePart_);
  layout->addLayout(buttons);
  connect(part_, &QComboBox::activated, this, [this](int i) {
    selectedPart_ = i;
    refresh();
  });
  connect(addPart_, &QPushButton::clicked, this, &BodyInspector::addPart);
  connect(removePart_, &QPushButton::clicked, this, &BodyInspector::removePart);
  return row;
}

void BodyInspector::addPart() {
  if (index_ < 0) return;
  SceneSpec scene = app::withPartAdded(document_->scene(), index_);
  const BodySpec& body = scene.bodies[static_cast<std::size_t>(index_)];
  selectedPart_ = static_cast<int>(body.shape.parts.size()) - 1;
  const QString name = QString::fromStdString(body.name);
  pushSceneEdit(undo_, document_, std::move(scene), tr("Add a part to %1").arg(name));
}

void BodyInspector::removePart() {
  if (index_ < 0) return;
  const BodySpec& body = document_->scene().bodies[static_cast<std::size_t>(index_)];
  if (body.shape.kind != ShapeSpec::Kind::Compound) return;
  const QString name = QString::fromStdString(body.name);
  SceneSpec scene = app::withPartRemoved(document_->scene(), index_, selectedPart_);
  selectedPart_ = std::max(0, selectedPart_ - 1);
  pushSceneEdit(undo_, document_, std::move(scene), tr("Remove part of %1").arg(name));
}

void BodyInspector::refreshParts(const BodySpec& body) {
  const bool compound = body.shape.kind == ShapeSpec::Kind::Compound;
  part_->clear();
  if (compound) {
    for (std::size_t k = 0; k < body.shape.parts.size(); ++k) {
      const ShapePart& p = body.shape.parts[k];
      part_->addItem(p.mesh ? tr("%1: mesh %2").arg(k + 1).arg(QString::fromStdString(p.meshFile))
                            : tr("%1: box").arg(k + 1));
    }
    selectedPart_ = std::clamp(selectedPart_, 0, part_->count() - 1);
    part_->setCurrentIndex(selectedPart_);
  } else {
    selectedPart_ = 0;
  }
  part_->setEnabled(compound);
  removePart_->setEnabled(compound);
  const ShapePart* part = compound ? &body.shape.parts[static_cast<std::size_t>(selectedPart_)] : nullptr;
  for (int i = 0; i < 3; ++i) {
    setText(partPosition_[i], part ? number(part->X_BP.position[i]) : QString());
    partPosition_[i]->setEnabled(part != nullptr);
  }
}

// mass, volume and centre of mass as the core computes them (a compound body's: of the union of its parts)
void BodyInspector::showMassProperties(const BodySpec& body) {
  Diagnostics diag;
  const auto g = makeBodyGeometry(body, document_->scene().baseDirectory, diag);
  if (!g) {
    massProperties_->setText(diag.items().empty()
                                 ? tr("unavailable")
                                 : tr("unavailable: %1").arg(QString::fromStdString(diag.items().front().message)));
    return;
  }
  // rounding noise of the union's sums (1e-17 m) shows as 0
  const Eigen::Vector3d c = g->mass.centerOfMass.unaryExpr([](double v) { return std::abs(v) < 1e-12 ? 0.0 : v; });
  const QString mass = g->mass.mass > 0 ? tr("%1 kg").arg(number(g->mass.mass)) : tr("no mass (fixed)");
  massProperties_->setText(tr("%1, volume %2 m³, centre of mass (%3, %4, %5) m in the body frame%6")
                               .arg(mass, QString::number(g->mass.volume, 'g', 6), QString::number(c.x(), 'g', 6),
                                    QString::number(c.y(), 'g', 6), QString::number(c.z(), 'g', 6),
                                    g->parts_B.empty() ? QString() : tr(", %1 parts").arg(g->parts_B.size())));
}

void BodyInspector::chooseColour() {
  if (index_ < 0) return;
  const QColor initial = color_->property("rgb").value<QColor>();
  const QColor chosen = QColorDialog::getColor(initial, this, tr("Body colour"));
  if (!chosen.isValid()) return;
  color_->setProperty("rgb", chosen);
  validate();
  commit();
}

QLineEdit* BodyInspector::addNumber(const char* objectName) {
  auto* edit = new QLineEdit(this);
  edit->setObjectName(QString::fromLatin1(objectName));
  edit->setMinimumWidth(50);
  connect(edit, &QLineEdit::textEdited, this, &BodyInspector::validate);
  connect(edit, &QLineEdit::editingFinished, this, &BodyInspector::commit);
  return edit;
}

QString BodyInspector::message() const { return message_->text(); }

void BodyInspector::setBodyIndex(int index) {
  if (index != index_) selectedPart_ = 0;
  index_ = index;
  refresh();
}

void BodyInspector::setText(QLineEdit* edit, const QString& text) {
  edit->setText(text);
  edit->setStyleSheet(QString());
  shown_[edit] = text;
}

bool BodyInspector::changed(const QLineEdit* edit) const { return edit->text() != shown_.value(edit); }

void BodyInspector::refresh() {
  refreshing_ = true;
  const SceneSpec& scene = document_->scene();
  if (index_ >= static_cast<int>(scene.bodies.size())) index_ = -1;
  const bool have = index_ >= 0;
  for (QWidget* w : findChildren<QWidget*>())
    if (w != message_) w->setEnabled(have);
  valid_ = true;
  message_->setText(have ? QString() : tr("Select a body in the scene tree."));
  message_->setStyleSheet(have ? QStringLiteral("color: #b71c1c;") : QStringLiteral("color: palette(mid);"));
  if (!have) {
    for (QLineEdit* e : findChildren<QLineEdit*>()) setText(e, QString());
    shape_->clear();
    part_->clear();
    massProperties_->clear();
    // no body, no colour: the swatch is emptied with the fields
    color_->setProperty("rgb", QVariant());
    color_->setText(QString());
    color_->setStyleSheet(QString());
    refreshing_ = false;
    return;
  }
  const BodySpec& body = scene.bodies[static_cast<std::size_t>(index_)];
  setText(name_, QString::fromStdString(body.name));
  const bool box = body.shape.kind == ShapeSpec::Kind::Box;
  const bool compound = body.shape.kind == ShapeSpec::Kind::Compound;
  shape_->setText(box        ? tr("box")
                  : compound ? tr("compound of %1 convex parts").arg(body.shape.parts.size())
                             : tr("mesh %1").arg(QString::fromStdString(body.shape.meshFile)));
  refreshParts(body);
  const ShapePart* part = compound ? &body.shape.parts[static_cast<std::size_t>(selectedPart_)] : nullptr;
  const bool boxSize = part ? !part->mesh : box;
  sizeLabel_->setText(part ? (boxSize ? tr("Part size (m)") : tr("Part scale"))
                           : (box ? tr("Size x, y, z (m)") : tr("Scale x, y, z")));
  const Eigen::Vector3d& size =
      part ? (boxSize ? part->size : part->scale) : (box ? body.shape.size : body.shape.scale);
  const Eigen::Vector3d rpy = rpyDegreesFromQuaternion(body.X_WB.orientation);
  for (int i = 0; i < 3; ++i) {
    setText(size_[i], number(size[i]));
    setText(position_[i], number(body.X_WB.position[i]));
    setText(rpy_[i], QString::number(rpy[i], 'f', 3).remove(QRegularExpression(QStringLiteral("\\.?0+$"))));
  }
  showMassProperties(body);
  massKind_->setCurrentIndex(body.mass ? 0 : body.density ? 1 : 2);
  setText(mass_, body.mass ? number(*body.mass) : body.density ? number(*body.density) : QString());
  mass_->setEnabled(massKind_->currentIndex() != 2);
  setText(material_, QString::fromStdString(body.material));
  setText(friction_, number(scene.settings.defaultFriction));
  fixed_->setChecked(body.fixed);
  const QColor c = toQColor(body.color);
  color_->setProperty("rgb", c);
  color_->setText(c.name());
  color_->setStyleSheet(
      QStringLiteral("background: %1; color: %2;").arg(c.name(), c.lightnessF() > 0.5 ? "black" : "white"));
  refreshing_ = false;
}

bool BodyInspector::candidate(SceneSpec& scene, QString& error) const {
  scene = document_->scene();
  BodySpec& body = scene.bodies[static_cast<std::size_t>(index_)];
  QStringList bad;
  auto parse = [&](const QLineEdit* edit, const QString& what, double& out) {
    if (!changed(edit)) return;  // untouched: keep the exact value
    bool ok = false;
    const double v = QLocale::c().toDouble(edit->text().trimmed(), &ok);
    if (!ok || !std::isfinite(v)) {
      bad << tr("%1: '%2' is not a number").arg(what, edit->text());
      return;
    }
    out = v;
  };
  body.name = name_->text().toStdString();
  // the size fields: the body's box size or mesh scale, or those of the compound body's chosen part
  const bool compound = body.shape.kind == ShapeSpec::Kind::Compound;
  ShapePart* part = compound ? &body.shape.parts[static_cast<std::size_t>(
                                   std::clamp(selectedPart_, 0, static_cast<int>(body.shape.parts.size()) - 1))]
                             : nullptr;
  const bool box = part ? !part->mesh : body.shape.kind == ShapeSpec::Kind::Box;
  Eigen::Vector3d& size = part ? (box ? part->size : part->scale) : (box ? body.shape.size : body.shape.scale);
  static const char* const axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    parse(size_[i], (box ? tr("size %1") : tr("scale %1")).arg(QLatin1String(axes[i])), size[i]);
    parse(position_[i], tr("position %1").arg(QLatin1String(axes[i])), body.X_WB.position[i]);
    if (part) parse(partPosition_[i], tr("part position %1").arg(QLatin1String(axes[i])), part->X_BP.position[i]);
  }
  if (changed(rpy_[0]) || changed(rpy_[1]) || changed(rpy_[2])) {
    Eigen::Vector3d rpy = rpyDegreesFromQuaternion(body.X_WB.orientation);
    static const char* const angles[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
      if (!changed(rpy_[i])) rpy[i] = QLocale::c().toDouble(shown_.value(rpy_[i]));
      parse(rpy_[i], QLatin1String(angles[i]), rpy[i]);
    }
    body.X_WB.orientation = quaternionFromRpyDegrees(rpy);
  }
  const int kind = massKind_->currentIndex();
  double value = body.mass ? *body.mass : body.density ? *body.density : 0;
  const bool kindChanged = kind != (body.mass ? 0 : body.density ? 1 : 2);
  if (kind != 2) {
    if (kindChanged && !changed(mass_) && mass_->text().isEmpty()) {
      bad << tr("%1: enter a value").arg(kind == 0 ? tr("mass") : tr("density"));
    } else if (kindChanged) {
      bool ok = false;
      value = QLocale::c().toDouble(mass_->text().trimmed(), &ok);
      if (!ok) bad << tr("mass: '%1' is not a number").arg(mass_->text());
    } else {
      parse(mass_, kind == 0 ? tr("mass") : tr("density"), value);
    }
  }
  body.mass.reset();
  body.density.reset();
  if (kind == 0) body.mass = value;
  if (kind == 1) body.density = value;
  body.material = material_->text().toStdString();
  parse(friction_, tr("default friction"), scene.settings.defaultFriction);
  body.fixed = fixed_->isChecked();
  const QColor c = color_->property("rgb").value<QColor>();
  if (c.isValid() && c != toQColor(document_->scene().bodies[static_cast<std::size_t>(index_)].color))
    body.color = Eigen::Vector3d(c.redF(), c.greenF(), c.blueF());
  error = bad.join('\n');
  return bad.isEmpty();
}

void BodyInspector::validate() {
  if (refreshing_ || index_ < 0) return;
  SceneSpec scene;
  QString error;
  valid_ = candidate(scene, error);
  if (valid_) {
    const Diagnostics diagnostics = app::validateScene(scene, document_->displayName().toStdString());
    QStringList lines;
    for (const Diagnostic& d : diagnostics.items())
      if (d.severity == Severity::Error) lines << inspectorText(d, scene);
    valid_ = lines.isEmpty();
    error = lines.join('\n');
  }
  message_->setText(error);
  for (QLineEdit* e : findChildren<QLineEdit*>())
    e->setStyleSheet(!valid_ && changed(e) ? QString::fromLatin1(kInvalidStyle) : QString());
}

void BodyInspector::commit() {
  if (refreshing_ || index_ < 0) return;
  validate();
  if (!valid_) return;  // refused: the message stays, the document is untouched
  SceneSpec scene;
  QString error;
  if (!candidate(scene, error)) return;
  const QString name = QString::fromStdString(scene.bodies[static_cast<std::size_t>(index_)].name);
  pushSceneEdit(undo_, document_, std::move(scene), tr("Edit %1").arg(name));
}

}  // namespace poise::gui
