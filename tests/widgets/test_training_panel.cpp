// The training panel (offscreen): an unreadable dataset folder is refused naming the file; training runs
// on a worker with one loss point per epoch and writes a model that loads and records the left-out scene;
// Cancel stops after an epoch and leaves a resumable checkpoint.
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest>

#include "tiny_dataset.h"
#include "poise/ml/diffusion_model.h"
#include "training_panel.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

class TestTrainingPanel : public QObject {
  Q_OBJECT

  QTemporaryDir dir_;
  QString data_;

 private Q_SLOTS:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    data_ = dir_.filePath(QStringLiteral("data"));
    QVERIFY(test::writeTinyDataset(data_.toStdString(), {"table", "balance"}, 4));
  }

  void refusesAFolderThatIsNoDataset() {
    TrainingPanel panel;
    QString error;
    QVERIFY(!panel.setDataset(dir_.path(), &error));
    QVERIFY2(error.startsWith(dir_.filePath(QStringLiteral("manifest.json"))), qPrintable(error));
    QVERIFY(!panel.findChild<QPushButton*>(QStringLiteral("trainingTrain"))->isEnabled());
  }

  void trainsAModelWithALiveLossCurve() {
    TrainingPanel panel;
    QVERIFY(panel.setDataset(data_));
    auto* exclude = panel.findChild<QComboBox*>(QStringLiteral("trainingExclude"));
    QCOMPARE(exclude->count(), 3);  // none, table, balance
    exclude->setCurrentIndex(2);
    QCOMPARE(panel.output(), QDir(data_).filePath(QStringLiteral("balance-out.pt")));
    panel.findChild<QSpinBox*>(QStringLiteral("trainingEpochs"))->setValue(3);
    auto* robustness = panel.findChild<QDoubleSpinBox*>(QStringLiteral("trainingRobustnessInput"));
    QCOMPARE(robustness->value(), 0.0);  // the paper's input by default
    robustness->setValue(50);
    auto* minSnr = panel.findChild<QDoubleSpinBox*>(QStringLiteral("trainingMinSnr"));
    QCOMPARE(minSnr->value(), 0.0);  // the paper's plain MSE by default
    QCOMPARE(panel.trainOptions().minSnrGamma, 0.0);
    minSnr->setValue(5);
    QCOMPARE(panel.trainOptions().minSnrGamma, 5.0);
    QCOMPARE(panel.trainOptions().epochs, 3);
    QSignalSpy trained(&panel, &TrainingPanel::modelTrained);
    panel.findChild<QPushButton*>(QStringLiteral("trainingTrain"))->click();
    QVERIFY(panel.isBusy());
    QVERIFY(panel.waitIdle(180000));
    QCOMPARE(trained.count(), 1);
    QCOMPARE(trained.at(0).at(0).toString(), panel.output());
    QCOMPARE(int(panel.lossPlot()->losses().size()), 3);
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Trained 3 epochs, final loss ")), qPrintable(panel.statusText()));
    const auto model = ml::DiffusionModel::load(panel.output().toStdString());
    QCOMPARE(model.metadata().epochs, 3);
    QCOMPARE(QString::fromStdString(model.metadata().excludedScene), QStringLiteral("balance"));
    QCOMPARE(model.metadata().finalLoss, panel.lossPlot()->losses().back());
    QCOMPARE(model.config().robustnessFeatureCap, 50.0);
  }

  void cancelKeepsAResumableCheckpoint() {
    TrainingPanel panel;
    QVERIFY(panel.setDataset(data_));
    panel.setOutput(dir_.filePath(QStringLiteral("long.pt")));
    panel.findChild<QSpinBox*>(QStringLiteral("trainingEpochs"))->setValue(100000);
    panel.train();
    QTRY_VERIFY_WITH_TIMEOUT(!panel.lossPlot()->losses().empty(), 120000);
    panel.cancel();
    QVERIFY(panel.waitIdle(120000));
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Stopped after epoch ")), qPrintable(panel.statusText()));
    QVERIFY(QFile::exists(dir_.filePath(QStringLiteral("long.pt.ckpt"))));
    QVERIFY(!QFile::exists(dir_.filePath(QStringLiteral("long.pt"))));
    const auto resumed = ml::DiffusionModel::fromCheckpoint(dir_.filePath(QStringLiteral("long.pt.ckpt")).toStdString());
    QVERIFY(resumed.parameterCount() > 0);
  }
};

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  TestTrainingPanel t;
  return QTest::qExec(&t, argc, argv);
}

#include "test_training_panel.moc"
