#pragma once
// SceneTreeModel: the bodies of a SceneDocument as an item model (one row per body, in scene order).
// Read-only for now; it follows the document (reset on every change).
#include <QAbstractItemModel>

namespace poise::app {
class SceneDocument;
}

namespace poise::gui {

class SceneTreeModel : public QAbstractItemModel {
  Q_OBJECT

 public:
  enum Column { NameColumn, ShapeColumn, FixedColumn, MassColumn, ColumnCount };
  enum Role {
    BodyIndexRole = Qt::UserRole + 1,  ///< int: index of the body in SceneSpec::bodies
    FixedRole,                         ///< bool
    MassRole,                          ///< double kg if the body gives a mass, else invalid
  };

  explicit SceneTreeModel(const app::SceneDocument* document, QObject* parent = nullptr);

  QModelIndex index(int row, int column, const QModelIndex& parent = QModelIndex()) const override;
  QModelIndex parent(const QModelIndex& child) const override;
  int rowCount(const QModelIndex& parent = QModelIndex()) const override;
  int columnCount(const QModelIndex& parent = QModelIndex()) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role = Qt::DisplayRole) const override;

 private:
  const app::SceneDocument* document_;
};

}  // namespace poise::gui
