// SceneTreeModel over a SceneDocument: one row per body with name, shape, fixed and mass; follows the document.
#include <QAbstractItemModelTester>
#include <QColor>
#include <QSignalSpy>
#include <QtTest>
#include <cmath>

#include "scene_document.h"
#include "scene_tree_model.h"
#include "test_support.h"

using poise::app::SceneDocument;
using poise::gui::SceneTreeModel;

namespace {

QString scenePath(const char* name) {
  return QString::fromStdString(poise::test::sourcePath(std::string("scenes/") + name));
}

QString text(const SceneTreeModel& model, int row, int column) {
  return model.data(model.index(row, column), Qt::DisplayRole).toString();
}

}  // namespace

class TestSceneTreeModel : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void emptyDocumentHasNoRows() {
    SceneDocument doc;
    SceneTreeModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QCOMPARE(model.rowCount(), 0);
    QCOMPARE(model.columnCount(), int(SceneTreeModel::ColumnCount));
    QCOMPARE(model.headerData(SceneTreeModel::NameColumn, Qt::Horizontal).toString(), QStringLiteral("Body"));
    QCOMPARE(model.headerData(SceneTreeModel::MassColumn, Qt::Horizontal).toString(), QStringLiteral("Mass"));
  }

  void rowsAreTheBodies_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<QStringList>("names");
    QTest::newRow("table") << "table.json" << QStringList{"ground", "leg_left", "leg_right", "top"};
    QTest::newRow("cantilever") << "cantilever.json" << QStringList{"ground", "pier", "beam", "counterweight"};
    QTest::newRow("balance") << "balance.json"
                             << QStringList{"ground", "leg_a", "leg_b", "lower_slab", "pivot", "upper_slab"};
    QTest::newRow("shelf") << "shelf.json" << QStringList{"ground", "side_left", "side_right", "top"};
  }

  void rowsAreTheBodies() {
    QFETCH(QString, scene);
    QFETCH(QStringList, names);
    SceneDocument doc;
    SceneTreeModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QSignalSpy reset(&model, &QAbstractItemModel::modelReset);
    poise::Diagnostics diagnostics;
    QVERIFY2(doc.load(scenePath(qPrintable(scene)), &diagnostics), diagnostics.format().c_str());
    QCOMPARE(reset.count(), 1);

    QCOMPARE(model.rowCount(), int(doc.scene().bodies.size()));
    QCOMPARE(model.rowCount(), names.size());
    for (int row = 0; row < names.size(); ++row) {
      QCOMPARE(text(model, row, SceneTreeModel::NameColumn), names[row]);
      QCOMPARE(model.data(model.index(row, 0), SceneTreeModel::BodyIndexRole).toInt(), row);
      QCOMPARE(model.rowCount(model.index(row, 0)), 0);  // bodies have no children
      QVERIFY(!model.parent(model.index(row, 0)).isValid());
    }
  }

  void columnsDescribeTheBody() {
    SceneDocument doc;
    QVERIFY(doc.load(scenePath("table.json")));
    SceneTreeModel model(&doc);
    // ground: fixed 20 × 20 × 1 box without mass
    QCOMPARE(text(model, 0, SceneTreeModel::ShapeColumn), QStringLiteral("box 20 × 20 × 1 m"));
    QCOMPARE(text(model, 0, SceneTreeModel::FixedColumn), QStringLiteral("yes"));
    QCOMPARE(text(model, 0, SceneTreeModel::MassColumn), QStringLiteral("—"));
    QVERIFY(model.data(model.index(0, 0), SceneTreeModel::FixedRole).toBool());
    QVERIFY(!model.data(model.index(0, 0), SceneTreeModel::MassRole).isValid());
    // leg_left: 0.6 × 2.4 × 2 box, 1 kg, movable
    QCOMPARE(text(model, 1, SceneTreeModel::ShapeColumn), QStringLiteral("box 0.6 × 2.4 × 2 m"));
    QCOMPARE(text(model, 1, SceneTreeModel::FixedColumn), QStringLiteral("no"));
    QCOMPARE(text(model, 1, SceneTreeModel::MassColumn), QStringLiteral("1 kg"));
    QCOMPARE(model.data(model.index(1, 0), SceneTreeModel::MassRole).toDouble(), 1.0);
    // the name column shows the body colour
    const QColor swatch = model.data(model.index(3, 0), Qt::DecorationRole).value<QColor>();
    const Eigen::Vector3d& colour = doc.scene().bodies[3].color;
    QVERIFY(std::abs(swatch.redF() - colour.x()) < 1e-3);
    QVERIFY(std::abs(swatch.greenF() - colour.y()) < 1e-3);
    QVERIFY(std::abs(swatch.blueF() - colour.z()) < 1e-3);
    QVERIFY(!model.data(model.index(3, 1), Qt::DecorationRole).isValid());
  }

  void densityIsShownWhenNoMassIsGiven() {
    SceneDocument doc;
    QVERIFY(doc.load(scenePath("table.json")));
    SceneTreeModel model(&doc);
    poise::SceneSpec edited = doc.scene();
    edited.bodies[3].mass.reset();
    edited.bodies[3].density = 500;
    doc.setScene(edited);
    QCOMPARE(text(model, 3, SceneTreeModel::MassColumn), QStringLiteral("ρ 500 kg/m³"));
  }

  void followsTheDocument() {
    SceneDocument doc;
    SceneTreeModel model(&doc);
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QVERIFY(doc.load(scenePath("balance.json")));
    QCOMPARE(model.rowCount(), 6);
    poise::SceneSpec edited = doc.scene();
    edited.bodies.pop_back();
    edited.bodies[1].name = "renamed";
    doc.setScene(edited);
    QCOMPARE(model.rowCount(), 5);
    QCOMPARE(text(model, 1, SceneTreeModel::NameColumn), QStringLiteral("renamed"));
    doc.clear();
    QCOMPARE(model.rowCount(), 0);
  }

  void invalidIndexesGiveNothing() {
    SceneDocument doc;
    QVERIFY(doc.load(scenePath("table.json")));
    SceneTreeModel model(&doc);
    QVERIFY(!model.index(4, 0).isValid());
    QVERIFY(!model.index(0, SceneTreeModel::ColumnCount).isValid());
    QVERIFY(!model.index(0, 0, model.index(0, 0)).isValid());
    QVERIFY(!model.data(QModelIndex()).isValid());
  }
};

QTEST_MAIN(TestSceneTreeModel)
#include "test_scene_tree_model.moc"
