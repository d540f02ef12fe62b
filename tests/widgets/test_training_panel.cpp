// The training panel (offscreen): an unreadable dataset folder is refused naming the file; training runs
// on a worker with one loss point per epoch and writes a model that loads and records the left-out scene;
// Cancel stops after an epoch and leaves a checkpoint that Resume continues to the same model (other options:
// refused, saying which); New Dataset generates a folder with the planner and uses it, refuses an unknown
// scene naming it, and Cancel keeps the finished units.
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest>

#include "poise/ml/diffusion_model.h"
#include "poise/placement/dataset.h"
#include "test_support.h"
#include "tiny_dataset.h"
#include "training_panel.h"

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
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Trained 3 epochs, final loss ")),
             qPrintable(panel.statusText()));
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
    const auto resumed =
        ml::DiffusionModel::fromCheckpoint(dir_.filePath(QStringLiteral("long.pt.ckpt")).toStdString());
    QVERIFY(resumed.parameterCount() > 0);
  }

  void resumeContinuesTheCheckpoint() {
    TrainingPanel panel;
    QVERIFY(panel.setDataset(data_));
    panel.setOutput(dir_.filePath(QStringLiteral("resumed.pt")));
    auto* resume = panel.findChild<QPushButton*>(QStringLiteral("trainingResume"));
    QVERIFY(!resume->isEnabled());  // no checkpoint yet
    panel.findChild<QSpinBox*>(QStringLiteral("trainingEpochs"))->setValue(400);
    panel.train();
    QTRY_VERIFY_WITH_TIMEOUT(!panel.lossPlot()->losses().empty(), 120000);
    panel.cancel();
    QVERIFY(panel.waitIdle(120000));
    QVERIFY(QFile::exists(dir_.filePath(QStringLiteral("resumed.pt.ckpt"))));
    QVERIFY(resume->isEnabled());
    // another seed is refused, naming the option
    panel.findChild<QSpinBox*>(QStringLiteral("trainingSeed"))->setValue(1);
    resume->click();
    QVERIFY(panel.waitIdle(120000));
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Training failed: ") +
                                           dir_.filePath(QStringLiteral("resumed.pt.ckpt"))) &&
                 panel.statusText().contains(QStringLiteral("was trained with seed = 0, this run asks for 1")),
             qPrintable(panel.statusText()));
    panel.findChild<QSpinBox*>(QStringLiteral("trainingSeed"))->setValue(0);
    QSignalSpy trained(&panel, &TrainingPanel::modelTrained);
    resume->click();
    QVERIFY(panel.isBusy());
    QVERIFY(panel.waitIdle(600000));
    QCOMPARE(trained.count(), 1);
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Trained 400 epochs, final loss ")),
             qPrintable(panel.statusText()));
    QCOMPARE(int(panel.lossPlot()->losses().size()), 400);  // the epochs before the resume too
    QCOMPARE(ml::DiffusionModel::load(panel.output().toStdString()).metadata().epochs, 400);
  }

  void newDatasetFromThePlanner() {
    TrainingPanel panel;
    auto* generate = panel.findChild<QPushButton*>(QStringLiteral("trainingGenerate"));
    QVERIFY(!generate->isEnabled());  // no folder yet
    const QString folder = dir_.filePath(QStringLiteral("new-data"));
    // an unknown scene: refused, naming it, nothing started
    panel.setNewDataset(QStringLiteral("table, nosuchscene"), QStringLiteral("cube"), 3, 0, folder);
    QVERIFY(generate->isEnabled());
    generate->click();
    QVERIFY(!panel.isBusy());
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Cannot make the dataset: ")) &&
                 panel.statusText().contains(QStringLiteral("nosuchscene")),
             qPrintable(panel.statusText()));
    QVERIFY(!QDir(folder).exists());
    // 3 placements on the Table: written, then used
    panel.setNewDataset(QStringLiteral("table"), QStringLiteral("cube"), 3, 0, folder);
    generate->click();
    QVERIFY(panel.isBusy());
    QVERIFY(panel.waitIdle(300000));
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Dataset written (1 units, 0 already there, ")),
             qPrintable(panel.statusText()));
    const Dataset data = readDataset(folder.toStdString());
    QCOMPARE(data.scenes.size(), std::size_t(1));
    QCOMPARE(data.scenes[0].placements.size(), std::size_t(3));
    QCOMPARE(panel.findChild<QComboBox*>(QStringLiteral("trainingExclude"))->count(), 2);  // none, table
    QVERIFY(panel.findChild<QPushButton*>(QStringLiteral("trainingTrain"))->isEnabled());
    // the same again: every unit is there already
    generate->click();
    QVERIFY(panel.waitIdle(300000));
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Dataset written (0 units, 1 already there, ")),
             qPrintable(panel.statusText()));
    // a big one cancelled at once keeps what it finished and says how to resume
    panel.setNewDataset(QStringLiteral("table, shelf"), QStringLiteral("cube"), 5000, 0,
                        dir_.filePath(QStringLiteral("big")));
    generate->click();
    QVERIFY(panel.isBusy());
    panel.cancel();
    QVERIFY(panel.waitIdle(300000));
    QVERIFY2(panel.statusText().startsWith(QStringLiteral("Dataset cancelled; its finished work units stay in ")),
             qPrintable(panel.statusText()));
  }
};

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  TestTrainingPanel t;
  return QTest::qExec(&t, argc, argv);
}

#include "test_training_panel.moc"
