// The denoising stepper (offscreen): a model file that cannot be read is refused naming the file; sampling
// runs off the GUI thread and gives exactly the candidates of the core sampler for the same seed and
// options; the step slider and the candidate box put the object at the traced poses, and all of that
// stepping is one undoable edit. With settling, one more step holds each candidate settled along gravity.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QUndoStack>
#include <QtTest>

#include "denoising_panel.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/sampler_config.h"
#include "poise/placement/settle.h"
#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "scene_edits.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

namespace {

// the Table scene with the cube to place, and the panel with the shipped all.pt loaded
struct TableWithModel {
  app::SceneDocument document;
  QUndoStack undo;
  DenoisingPanel panel{&document, &undo};
  bool ready = false;
  TableWithModel() {
    const auto cube = loadObject(test::sourcePath("scenes/objects/cube.json"));
    if (!document.load(QString::fromStdString(test::sourcePath("scenes/table.json"))) || !cube.ok()) return;
    document.setScene(app::withObject(document.scene(), cube.value->body));
    ready = panel.loadModel(QString::fromStdString(test::sourcePath("models/all.pt")));
  }
};

// the clouds (and robustness field) of the document's scene and object, as the panel's job makes them
PlacementProblem documentClouds(const app::SceneDocument& document) {
  return PlacementProblem(document.scene(), ObjectSpec{*document.scene().object, document.scene().baseDirectory}, {});
}

// the core sampler's candidates in those clouds with the shipped all.pt
std::vector<Pose> coreCandidates(const PlacementProblem& clouds, const ml::SampleOptions& options) {
  return ml::DiffusionModel::load(test::sourcePath("models/all.pt"))
      .sample(ml::sceneInputFrom(clouds), clouds.objectCloud().points, clouds.objectCloud().normals, options);
}

bool samePose(const Pose& a, const Pose& b) {
  return (a.position - b.position).norm() < 1e-12 && a.orientation.angularDistance(b.orientation) < 1e-9;
}

}  // namespace

class TestDenoisingPanel : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void refusesAnUnreadableModel() {
    app::SceneDocument document;
    QUndoStack undo;
    DenoisingPanel panel(&document, &undo);
    QString error;
    const QString missing = QStringLiteral("/nonexistent/model.pt");
    QVERIFY(!panel.loadModel(missing, &error));
    QVERIFY2(error.startsWith(missing + QStringLiteral(": ")), qPrintable(error));
    QVERIFY(!panel.hasModel());
    QVERIFY(!panel.findChild<QPushButton*>(QStringLiteral("denoiseSample"))->isEnabled());
  }

  void samplesAndStepsThroughTheTrace() {
    TableWithModel fixture;
    QVERIFY(fixture.ready);
    auto& [document, undo, panel, ready] = fixture;
    const Pose before = document.scene().object->X_WB;
    const QString info = panel.findChild<QLabel*>(QStringLiteral("denoiseModel"))->text();
    QVERIFY2(info.startsWith(
                 QStringLiteral("all.pt: unet denoiser, knn context with robustness input (cap 50 N), 1600 epochs, ")),
             qPrintable(info));
    auto* sampleButton = panel.findChild<QPushButton*>(QStringLiteral("denoiseSample"));
    QVERIFY(sampleButton->isEnabled());
    // typed values within the command line's limits are taken as they are, not clamped
    auto* count = panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"));
    count->setValue(200);
    QCOMPARE(count->value(), 200);
    count->setValue(3);
    panel.findChild<QSpinBox*>(QStringLiteral("sampler_steps"))->setValue(10);
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseSeed"))->setValue(4);
    const int undoBefore = undo.count();
    sampleButton->click();
    QVERIFY(panel.isBusy());
    QVERIFY(!sampleButton->isEnabled());
    QVERIFY(panel.waitIdle(180000));
    QCOMPARE(panel.stepCount(), 10);
    QCOMPARE(panel.candidateCount(), 3);
    QVERIFY2(panel.summaryText().contains(QStringLiteral(" of 3 candidates valid")), qPrintable(panel.summaryText()));

    // the same candidates as the core sampler with the same scene, seed and options
    ml::SampleOptions options;
    options.count = 3;
    options.steps = 10;
    options.seed = 4;
    const auto expected = coreCandidates(documentClouds(document), options);
    for (int c = 0; c < 3; ++c) QVERIFY(samePose(panel.poseAt(c, 10), expected[static_cast<std::size_t>(c)]));

    // after sampling the object shows candidate 1's final pose; the slider and the box move it
    QVERIFY(samePose(document.scene().object->X_WB, expected[0]));
    panel.setStep(0);
    QVERIFY(samePose(document.scene().object->X_WB, panel.poseAt(0, 0)));
    QVERIFY(panel.stepText().startsWith(QStringLiteral("Start: x_T, pure noise (t = 100).")));
    // the 5th step: t = 100 - 4·10 = 60 → 50; on the estimate the guided steps count back from the last:
    // the 10th, 8th, 6th…
    panel.setStep(5);
    QVERIFY(samePose(document.scene().object->X_WB, panel.poseAt(0, 5)));
    QVERIFY2(panel.stepText().startsWith(QStringLiteral("Step 5 of 10: t = 60 → 50, not guided.")),
             qPrintable(panel.stepText()));
    panel.setStep(6);
    QVERIFY2(panel.stepText().startsWith(QStringLiteral("Step 6 of 10: t = 50 → 40, guided, J = ")),
             qPrintable(panel.stepText()));
    panel.setCandidate(2);
    QVERIFY(samePose(document.scene().object->X_WB, panel.poseAt(2, 6)));
    QVERIFY(panel.stepText().contains(QStringLiteral("Candidate 3 of 3, final pose: ")));
    QVERIFY(!samePose(panel.poseAt(2, 6), panel.poseAt(0, 6)));

    // all of it is one edit
    QCOMPARE(undo.count(), undoBefore + 1);
    undo.undo();
    QVERIFY(samePose(document.scene().object->X_WB, before));
    // the panel follows the undo: the object stands on no step now, and the text says so
    QVERIFY2(panel.stepText().startsWith(QStringLiteral("The object has been moved off the denoising path")),
             qPrintable(panel.stepText()));
    // redo puts it back on candidate 3's step 6: the slider shows that step, and redo stays possible
    panel.setStep(2);  // while off the path a step moves the object (one more merged edit)
    undo.undo();
    undo.redo();
    QVERIFY(samePose(document.scene().object->X_WB, panel.poseAt(2, 2)));
    QVERIFY2(panel.stepText().startsWith(QStringLiteral("Step 2 of 10: ")), qPrintable(panel.stepText()));
    QVERIFY(!undo.canRedo());
  }

  // a model trained on another object than the one to place says so (the plate's model, the cube)
  void warnsOfAModelForAnotherObject() {
    TableWithModel fixture;
    QVERIFY(fixture.ready);
    auto& [document, undo, panel, ready] = fixture;
    auto* warning = panel.findChild<QLabel*>(QStringLiteral("denoiseMismatch"));
    QVERIFY(warning->isHidden());  // all.pt does not say which object it placed
    QVERIFY(panel.loadModel(QString::fromStdString(test::sourcePath("models/plate-table-out.pt"))));
    QVERIFY(!warning->isHidden());
    QCOMPARE(warning->text(),
             QString("Warning: this model was trained to place \"plate\", not \"cube\"; its placements of "
                     "another object are not meaningful."));
    const auto plate = loadObject(test::sourcePath("scenes/objects/plate.json"));
    QVERIFY(plate.ok());
    document.setScene(app::withObject(document.scene(), plate.value->body));
    QVERIFY(warning->isHidden());
  }

  // the form: an editor for every field of the one declaration, the poise preset by default, the paper's one
  // box away, candidate for candidate the core sampler's; a combination the rules refuse is a message
  void theFormIsTheLibrarysConfiguration() {
    TableWithModel fixture;
    QVERIFY(fixture.ready);
    auto& [document, undo, panel, ready] = fixture;
    for (const ml::SamplerField& f : ml::samplerFields()) {
      QWidget* editor = panel.findChild<QWidget*>(QStringLiteral("sampler_%1").arg(QString::fromStdString(f.key)));
      QVERIFY2(editor, f.key.c_str());
      QVERIFY2(editor->toolTip().contains(QString::fromStdString(f.help)), f.key.c_str());
    }
    auto* preset = panel.findChild<QComboBox*>(QStringLiteral("samplerPreset"));
    auto* guidance = panel.findChild<QDoubleSpinBox*>(QStringLiteral("sampler_guidance"));
    auto* guideOn = panel.findChild<QComboBox*>(QStringLiteral("sampler_guide_on"));
    auto* contact = panel.findChild<QDoubleSpinBox*>(QStringLiteral("sampler_contact_step"));
    QCOMPARE(preset->currentIndex(), 0);  // poise
    QCOMPARE(guidance->value(), 0.03);
    QCOMPARE(guideOn->currentText(), QStringLiteral("estimate"));
    QCOMPARE(contact->value(), 1.0);
    preset->setCurrentIndex(1);
    QCOMPARE(guidance->value(), 0.1);
    QCOMPARE(guideOn->currentText(), QStringLiteral("sample"));
    QCOMPARE(contact->value(), 0.0);
    QCOMPARE(panel.findChild<QDoubleSpinBox*>(QStringLiteral("sampler_lateral_sigma"))->value(), 0.25);
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(3);
    panel.findChild<QSpinBox*>(QStringLiteral("sampler_steps"))->setValue(10);
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseSeed"))->setValue(5);
    panel.findChild<QPushButton*>(QStringLiteral("denoiseSample"))->click();
    QVERIFY(!preset->isEnabled());  // not while sampling
    QVERIFY(panel.waitIdle(180000));
    QVERIFY(preset->isEnabled());
    ml::SampleOptions options(ml::SamplerConfig::preset("paper"));
    options.count = 3;
    options.steps = 10;
    options.seed = 5;
    const auto expected = coreCandidates(documentClouds(document), options);
    for (int c = 0; c < 3; ++c) QVERIFY(samePose(panel.poseAt(c, 10), expected[static_cast<std::size_t>(c)]));
    // back to poise, then a correction on the sample: refused with the core's message, nothing sampled
    preset->setCurrentIndex(0);
    QCOMPARE(contact->value(), 1.0);
    guideOn->setCurrentIndex(0);
    panel.findChild<QPushButton*>(QStringLiteral("denoiseSample"))->click();
    QVERIFY(!panel.isBusy());
    QCOMPARE(panel.summaryText(), QStringLiteral("Cannot sample: contact_step = 1: the corrections move the network's "
                                                 "clean estimate; set guide_on = estimate (or contact_step = 0)"));
  }

  void settlingAddsALastStep() {
    TableWithModel fixture;
    QVERIFY(fixture.ready);
    auto& [document, undo, panel, ready] = fixture;
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(4);
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseSeed"))->setValue(2);
    auto* settle = panel.findChild<QCheckBox*>(QStringLiteral("denoiseSettle"));
    QVERIFY(!settle->isChecked());  // no settling by default
    settle->setChecked(true);
    panel.findChild<QPushButton*>(QStringLiteral("denoiseSample"))->click();
    QVERIFY(!settle->isEnabled());  // not while sampling
    QVERIFY(panel.waitIdle(180000));
    QVERIFY(settle->isEnabled());
    QCOMPARE(panel.stepCount(), 51);
    panel.setStep(50);  // the last denoising step counts the 50 of the trace
    QVERIFY2(panel.stepText().startsWith(QStringLiteral("Step 50 of 50: ")), qPrintable(panel.stepText()));

    ml::SampleOptions options;
    options.count = 4;
    options.seed = 2;
    const PlacementProblem clouds = documentClouds(document);
    const auto expected = coreCandidates(clouds, options);
    int settledCount = 0;
    for (int c = 0; c < 4; ++c) {
      const Pose& sampled = expected[static_cast<std::size_t>(c)];
      QVERIFY(samePose(panel.poseAt(c, 50), sampled));
      const SettleResult r = settleAlongGravity(clouds.evaluator(), sampled);
      QVERIFY(samePose(panel.poseAt(c, 51), r.X_WO));
      // straight down or up only, unless levelled (by that angle)
      const double turned = panel.poseAt(c, 51).orientation.angularDistance(sampled.orientation) * 180 / M_PI;
      QVERIFY(std::abs(turned - r.levelledDegrees) < 1e-6);
      if (r.levelledDegrees == 0) QVERIFY((panel.poseAt(c, 51).position - sampled.position).head<2>().norm() < 1e-12);
      panel.setCandidate(c);
      panel.setStep(51);
      QVERIFY(samePose(document.scene().object->X_WB, r.X_WO));
      const QString levelled =
          r.levelledDegrees > 0 ? QStringLiteral(" and levelled by %1°").arg(r.levelledDegrees, 0, 'f', 1) : QString();
      const QString expectedText =
          r.settled ? QStringLiteral("Settled: moved %1 cm %2%3 to rest on top.")
                          .arg(std::abs(r.shift) * 100, 0, 'f', 1)
                          .arg(r.shift >= 0 ? QStringLiteral("up") : QStringLiteral("down"), levelled)
                    : QStringLiteral("Not settled: resting contact is more than 10 cm away; the sampled pose is kept.");
      QVERIFY2(panel.stepText().startsWith(expectedText), qPrintable(panel.stepText()));
      // the validity shown is the settled pose's
      const bool valid = clouds.evaluator().evaluate(r.X_WO, ValidityOptions{{}, "lp", false}).valid;
      QVERIFY(panel.stepText().contains(valid ? QStringLiteral("final pose: valid")
                                              : QStringLiteral("final pose: invalid")));
      settledCount += r.settled ? 1 : 0;
    }
    QVERIFY(settledCount > 0);  // all.pt's candidates end within centimetres of the top
  }
};

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  TestDenoisingPanel t;
  return QTest::qExec(&t, argc, argv);
}

#include "test_denoising_panel.moc"
