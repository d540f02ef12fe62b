#include "scene_tree_model.h"

#include <QColor>
#include <QFileInfo>
#include <algorithm>

#include "scene_document.h"

namespace poise::gui {

namespace {

QString number(double value) { return QString::number(value, 'g', 4); }

QString shapeText(const ShapeSpec& shape) {
  if (shape.kind == ShapeSpec::Kind::Box)
    return QStringLiteral("box %1 × %2 × %3 m")
        .arg(number(shape.size.x()), number(shape.size.y()), number(shape.size.z()));
  if (shape.kind == ShapeSpec::Kind::Compound) return QStringLiteral("compound, %1 parts").arg(shape.parts.size());
  QString text = QStringLiteral("mesh %1").arg(QFileInfo(QString::fromStdString(shape.meshFile)).fileName());
  if (shape.scale != Eigen::Vector3d::Ones())
    text += QStringLiteral(" × (%1, %2, %3)")
                .arg(number(shape.scale.x()), number(shape.scale.y()), number(shape.scale.z()));
  return text;
}

QString massText(const BodySpec& body) {
  if (body.mass) return QStringLiteral("%1 kg").arg(number(*body.mass));
  if (body.density) return QStringLiteral("ρ %1 kg/m³").arg(number(*body.density));
  return QStringLiteral("—");
}

QColor swatch(const Eigen::Vector3d& rgb) {
  return QColor::fromRgbF(static_cast<float>(std::clamp(rgb.x(), 0.0, 1.0)),
                          static_cast<float>(std::clamp(rgb.y(), 0.0, 1.0)),
                          static_cast<float>(std::clamp(rgb.z(), 0.0, 1.0)));
}

}  // namespace

SceneTreeModel::SceneTreeModel(const app::SceneDocument* document, QObject* parent)
    : QAbstractItemModel(parent), document_(document) {
  connect(document_, &app::SceneDocument::aboutToChange, this, &SceneTreeModel::beginResetModel);
  connect(document_, &app::SceneDocument::changed, this, &SceneTreeModel::endResetModel);
}

QModelIndex SceneTreeModel::index(int row, int column, const QModelIndex& parent) const {
  if (!hasIndex(row, column, parent)) return {};
  return createIndex(row, column);
}

QModelIndex SceneTreeModel::parent(const QModelIndex&) const { return {}; }

int SceneTreeModel::rowCount(const QModelIndex& parent) const {
  if (parent.isValid()) return 0;  // bodies have no children (yet)
  return static_cast<int>(document_->scene().bodies.size());
}

int SceneTreeModel::columnCount(const QModelIndex& parent) const { return parent.isValid() ? 0 : ColumnCount; }

QVariant SceneTreeModel::data(const QModelIndex& index, int role) const {
  if (!checkIndex(index, CheckIndexOption::IndexIsValid | CheckIndexOption::ParentIsInvalid)) return {};
  const BodySpec& body = document_->scene().bodies[static_cast<std::size_t>(index.row())];
  switch (role) {
    case Qt::DisplayRole:
      switch (index.column()) {
        case NameColumn:
          return QString::fromStdString(body.name);
        case ShapeColumn:
          return shapeText(body.shape);
        case FixedColumn:
          return body.fixed ? tr("yes") : tr("no");
        case MassColumn:
          return massText(body);
      }
      break;
    case Qt::DecorationRole:
      if (index.column() == NameColumn) return swatch(body.color);
      break;
    case Qt::ToolTipRole:
      return tr("%1: %2, material '%3'%4")
          .arg(QString::fromStdString(body.name), shapeText(body.shape), QString::fromStdString(body.material),
               body.fixed ? tr(", fixed") : QString());
    case BodyIndexRole:
      return index.row();
    case FixedRole:
      return body.fixed;
    case MassRole:
      return body.mass ? QVariant(*body.mass) : QVariant();
  }
  return {};
}

QVariant SceneTreeModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (orientation != Qt::Horizontal || role != Qt::DisplayRole) return {};
  switch (section) {
    case NameColumn:
      return tr("Body");
    case ShapeColumn:
      return tr("Shape");
    case FixedColumn:
      return tr("Fixed");
    case MassColumn:
      return tr("Mass");
  }
  return {};
}

}  // namespace poise::gui
