// The guidance studio and the denoising panel's overlay (offscreen): all candidates as ghosts in their
// verdict's colours at the slider's step, the selected one's path and step arrows (the guidance part along
// −∇J, both magnified by the factor the text names); an A/B run from the same seeds; the candidate table
// (values of the reports, sorting, double-click selects); the per-step chart series (the trace's numbers);
// a γ sweep with one run per value (the same candidates as the core sampler), a point loaded into the panel;
// export as `sample --out` JSON; Cancel; Play.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QHeaderView>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>
#include <algorithm>

#include "denoising_panel.h"
#include "guidance_studio.h"
#include "jobs/job.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/pose_representation.h"
#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "scene_edits.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

namespace {

// the Table scene with the cube, the panel with the shipped all.pt, and the studio beside it
struct Studio {
  app::SceneDocument document;
  QUndoStack undo;
  DenoisingPanel panel{&document, &undo};
  GuidanceStudio studio{&document, &panel};
  bool ready = false;
  Studio() {
    const auto cube = loadObject(test::sourcePath("scenes/objects/cube.json"));
    if (!document.load(QString::fromStdString(test::sourcePath("scenes/table.json"))) || !cube.ok()) return;
    document.setScene(app::withObject(document.scene(), cube.value->body));
    ready = panel.loadModel(QString::fromStdString(test::sourcePath("models/all.pt")));
    // the paper's sampler: the arrows and charts measured here are its guidance steps
    panel.findChild<QComboBox*>(QStringLiteral("samplerPreset"))->setCurrentIndex(1);
  }
  // K candidates, 10 steps (or `steps`), seed 3; `compareWith` ≥ 0 also samples run B with that γ
  bool sample(int count, double compareWith = -1, int steps = 10) {
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(count);
    panel.findChild<QSpinBox*>(QStringLiteral("sampler_steps"))->setValue(steps);
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseSeed"))->setValue(3);
    panel.findChild<QCheckBox*>(QStringLiteral("denoiseCompare"))->setChecked(compareWith >= 0);
    if (compareWith >= 0) panel.findChild<QDoubleSpinBox*>(QStringLiteral("denoiseGuidanceB"))->setValue(compareWith);
    panel.sample();
    return panel.isBusy() && panel.waitIdle(180000) && panel.run(0) != nullptr;
  }
};

std::vector<Pose> coreCandidates(const app::SceneDocument& document, int count, double gamma) {
  const PlacementProblem clouds(document.scene(), ObjectSpec{*document.scene().object, document.scene().baseDirectory},
                                {});
  ml::SampleOptions o(ml::SamplerConfig::preset("paper"));
  o.count = count;
  o.steps = 10;
  o.seed = 3;
  o.guidance = gamma;
  return ml::DiffusionModel::load(test::sourcePath("models/all.pt"))
      .sample(ml::sceneInputFrom(clouds), clouds.objectCloud().points, clouds.objectCloud().normals, o);
}

bool samePose(const Pose& a, const Pose& b) {
  return (a.position - b.position).norm() < 1e-12 && a.orientation.angularDistance(b.orientation) < 1e-9;
}

}  // namespace

class TestGuidanceStudio : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void ghostsPathAndArrowsFollowTheStep() {
    Studio f;
    QVERIFY(f.ready);
    QSignalSpy overlays(&f.panel, &DenoisingPanel::overlayChanged);
    QVERIFY(f.sample(4, -1, 50));
    QVERIFY(!overlays.isEmpty());
    const DenoisingRun& run = *f.panel.run(0);
    const ml::SampleTrace& trace = run.proposal.trace;
    // the 49th step (guided: the 1st, 3rd, … of 50), the candidate with the shortest arrows there
    const int step = 49;
    int sel = 0;
    const auto longestAt = [&](int c) {
      return std::max((run.poseAt(c, step).position - run.poseAt(c, step - 1).position).norm(),
                      trace.guidanceMoves[step - 1][static_cast<std::size_t>(c)]);
    };
    for (int c = 1; c < 4; ++c)
      if (longestAt(c) < longestAt(sel)) sel = c;
    QVERIFY(trace.guided[step - 1]);
    f.panel.setCandidate(sel);
    f.panel.setStep(step);
    const auto su = static_cast<std::size_t>(step - 1), cu = static_cast<std::size_t>(sel);
    const ViewOverlay o = f.panel.overlay();
    // the three others, each at its pose after that step, in its final verdict's colour
    QCOMPARE(o.ghosts.size(), std::size_t(3));
    std::size_t k = 0;
    for (int c = 0; c < 4; ++c) {
      if (c == sel) continue;
      const auto& g = o.ghosts[k++];
      QVERIFY(samePose(g.X_WO, run.poseAt(c, step)));
      QCOMPARE(g.color, verdictColor(verdictOf(run.proposal.candidates[static_cast<std::size_t>(c)].report)));
    }
    // the selected candidate's path: x_T, the 50 steps
    QCOMPARE(o.path_W.size(), std::size_t(51));
    QVERIFY((o.path_W.back() - run.poseAt(sel, 50).position).norm() < 1e-12);
    // the whole step (blue) and its guidance part (red, along −∇J, |γ∇J| long), magnified alike
    QCOMPARE(o.arrows.size(), std::size_t(2));
    const double scale = f.panel.arrowScale();
    const Eigen::Vector3d from = run.poseAt(sel, step - 1).position;
    QVERIFY((o.arrows[0].from_W - from).norm() < 1e-12);
    QVERIFY(((o.arrows[0].to_W - from) / scale - (run.poseAt(sel, step).position - from)).norm() < 1e-12);
    const Eigen::Vector3d g = trace.gradients[su][cu].head<3>();
    const Eigen::Vector3d red = (o.arrows[1].to_W - from) / scale;
    QVERIFY(std::abs(red.norm() - trace.guidanceMoves[su][cu]) < 1e-12);
    QVERIFY(red.normalized().dot(-g.normalized()) > 1 - 1e-9);  // on the sample: −γ∇J itself
    // the rotation columns change as −γ ∂J/∂(columns) (the position's gradient is taken in the sampler's
    // normalised units, the rotation's as is)
    const ml::Vector9d& change = trace.guidanceSteps[su][cu];
    QVERIFY((change.tail<6>() + run.gamma() * trace.gradients[su][cu].tail<6>()).norm() <=
            1e-9 * std::max(1.0, change.tail<6>().norm()));
    // arrows shorter than 7.5 cm are magnified by a round factor (1, 2 or 5 × 10^k) to draw the longer one 6 to
    // 15 cm long, and the text names it; longer ones are drawn to scale
    const double drawn = std::max((o.arrows[0].to_W - from).norm(), (o.arrows[1].to_W - from).norm());
    if (longestAt(sel) < 0.075) {
      QVERIFY2(scale > 1 && drawn > 0.06 && drawn <= 0.15 + 1e-12,
               qPrintable(QStringLiteral("%1 %2").arg(scale).arg(drawn)));
      QVERIFY2(f.panel.stepText().contains(QStringLiteral("(arrows × %1).").arg(scale)),
               qPrintable(f.panel.stepText()));
    } else {
      QCOMPARE(scale, 1.0);
      QVERIFY2(f.panel.stepText().contains(QStringLiteral("(arrows to scale).")), qPrintable(f.panel.stepText()));
    }
    QVERIFY2(f.panel.stepText().contains(QStringLiteral("\nDenoising moves it ")), qPrintable(f.panel.stepText()));
    // the guidance's rotation: an arc of radius 12 cm about its axis through the centre, a quarter turn at most
    QCOMPARE(o.lines.size(), std::size_t(1));
    const auto& arc = o.lines.front().p_W;
    QCOMPARE(arc.size(), std::size_t(33));
    for (const auto& p : arc) QVERIFY(std::abs((p - from).norm() - 0.12) < 1e-9);
    // it sweeps the guidance's turn, magnified to about a quarter turn when smaller
    const double swept = std::acos(std::clamp((arc.front() - from).dot(arc.back() - from) / (0.12 * 0.12), -1.0, 1.0));
    const double turn = f.panel.guidanceRotation(step, sel).angle(), sweep = turn * f.panel.arcScale();
    QVERIFY2(std::abs(swept - std::min(sweep, 2 * M_PI - sweep)) < 1e-6,
             qPrintable(QString("%1 vs %2").arg(swept).arg(sweep)));
    if (f.panel.arcScale() > 1) QVERIFY(sweep > 1.5708 / 2.6 && sweep <= 1.5708 + 1e-9);
    QVERIFY(f.panel.stepText().contains(QStringLiteral(" Guidance turns it ")));
    // the scene points that hold most of J's pair sum, marked in their robustness colour
    const auto dominant = f.panel.dominantScenePoints();
    QCOMPARE(o.markers.size(), dominant.points.size());
    if (!dominant.points.empty()) {
      QVERIFY(dominant.fraction >= 0.9 || dominant.points.size() == 48);
      const auto shares = run.sceneShares(sel, step);
      QCOMPARE(dominant.points.front().second, *std::max_element(shares.begin(), shares.end()));
      QVERIFY(
          (o.markers.front().p_W - run.proposal.scene.points[static_cast<std::size_t>(dominant.points.front().first)])
              .norm() < 1e-12);
      QVERIFY2(f.panel.stepText().contains(QStringLiteral(" (marked) hold")), qPrintable(f.panel.stepText()));
    }
    // the last step, unguided (only the blue arrow), moves centimetres: magnified when below 7.5 cm
    f.panel.setStep(50);
    QCOMPARE(f.panel.overlay().arrows.size(), std::size_t(1));
    const double last = (run.poseAt(sel, 50).position - run.poseAt(sel, 49).position).norm();
    QCOMPARE(f.panel.arrowScale() > 1, last < 0.075);
    // a valid candidate's final pose rests on the top: J's pair sum is there, and the marked points hold most of it
    int valid = -1;
    for (int c = 0; c < 4 && valid < 0; ++c)
      if (run.proposal.candidates[static_cast<std::size_t>(c)].report.valid) valid = c;
    QVERIFY(valid >= 0);
    f.panel.setCandidate(valid);
    const auto resting = f.panel.dominantScenePoints();
    QVERIFY(!resting.points.empty());
    QVERIFY(resting.fraction >= 0.9 || resting.points.size() == 48);
    QCOMPARE(f.panel.overlay().markers.size(), resting.points.size());
    for (const auto& [i, share] : resting.points)
      QVERIFY(run.proposal.scene.points[static_cast<std::size_t>(i)].z() > 2.29);
    // x_T: no arrows
    f.panel.setStep(0);
    QVERIFY(f.panel.overlay().arrows.empty());
    // unchecked: no ghosts, no path
    f.panel.findChild<QCheckBox*>(QStringLiteral("denoiseGhosts"))->setChecked(false);
    QVERIFY(f.panel.overlay().ghosts.empty());
    QVERIFY(f.panel.overlay().path_W.empty());
    // a new scene drops the runs and the overlay
    QVERIFY(f.document.load(QString::fromStdString(test::sourcePath("scenes/shelf.json"))));
    QVERIFY(!f.panel.run(0));
    QVERIFY(f.panel.overlay().empty());
  }

  void comparesTwoRunsFromTheSameSeeds() {
    Studio f;
    QVERIFY(f.ready);
    QVERIFY(f.sample(3, 0));
    QVERIFY(f.panel.run(1));
    const DenoisingRun &a = *f.panel.run(0), &b = *f.panel.run(1);
    QCOMPARE(a.gamma(), 0.1);
    QCOMPARE(b.gamma(), 0.0);
    // the same start noise; B is the core sampler's guidance-free batch, A its guided one
    for (int c = 0; c < 3; ++c) QVERIFY(samePose(a.poseAt(c, 0), b.poseAt(c, 0)));
    const auto guided = coreCandidates(f.document, 3, 0.1), free = coreCandidates(f.document, 3, 0);
    for (int c = 0; c < 3; ++c) {
      QVERIFY(samePose(a.poseAt(c, 10), guided[static_cast<std::size_t>(c)]));
      QVERIFY(samePose(b.poseAt(c, 10), free[static_cast<std::size_t>(c)]));
    }
    QVERIFY2(f.panel.summaryText().startsWith(QStringLiteral("A (γ = 0.1 every 2): ")),
             qPrintable(f.panel.summaryText()));
    QVERIFY2(f.panel.summaryText().contains(QStringLiteral("\nB (γ = 0 (no guidance)): ")),
             qPrintable(f.panel.summaryText()));
    // overlaid: A's two others orange, all three of B blue (the selected one more opaque)
    const ViewOverlay o = f.panel.overlay();
    QCOMPARE(o.ghosts.size(), std::size_t(5));
    for (int k = 0; k < 2; ++k) QCOMPARE(o.ghosts[static_cast<std::size_t>(k)].color, QColor(230, 97, 1));
    for (int k = 2; k < 5; ++k) QCOMPARE(o.ghosts[static_cast<std::size_t>(k)].color, QColor(33, 102, 172));
    QCOMPARE(o.ghosts[2].opacity, 0.75);
    QVERIFY(samePose(o.ghosts[2].X_WO, b.poseAt(0, 10)));
    // both verdict tables: the studio's run box switches
    f.studio.setTableRun(1);
    QCOMPARE(f.studio.tableRun(), 1);
    auto* table = f.studio.findChild<QTableWidget*>(QStringLiteral("studioTable"));
    QCOMPARE(table->rowCount(), 3);
    table->sortItems(0);
    for (int c = 0; c < 3; ++c) {
      QCOMPARE(table->item(c, 1)->text(),
               verdictName(verdictOf(b.proposal.candidates[static_cast<std::size_t>(c)].report)));
    }
  }

  void tableShowsSortsAndSelects() {
    Studio f;
    QVERIFY(f.ready);
    QVERIFY(f.sample(6));
    const DenoisingRun& run = *f.panel.run(0);
    auto* table = f.studio.findChild<QTableWidget*>(QStringLiteral("studioTable"));
    QCOMPARE(table->rowCount(), 6);
    table->sortItems(0);
    for (int c = 0; c < 6; ++c) {
      const ValidityReport& r = run.proposal.candidates[static_cast<std::size_t>(c)].report;
      QCOMPARE(table->item(c, 0)->text(), QString::number(c + 1));
      QCOMPARE(table->item(c, 2)->text(), QString::number(r.maxPenetration * 1000, 'g', 3));
      QCOMPARE(table->item(c, 3)->text(), QString::number(run.clearanceAt(c, 10).gap * 1000, 'g', 3));
      QCOMPARE(table->item(c, 4)->text(),
               r.robustnessComputed ? QString::number(r.minRobustness, 'g', 3) : QStringLiteral("–"));
    }
    // sorted by gap, descending: the first row has the largest gap
    table->sortItems(3, Qt::DescendingOrder);
    double largest = 0;
    for (int c = 0; c < 6; ++c) largest = std::max(largest, run.clearanceAt(c, 10).gap);
    const int first = table->item(0, 0)->data(Qt::UserRole).toInt();
    QCOMPARE(run.clearanceAt(first, 10).gap, largest);
    // a double-click shows that candidate
    f.studio.show();
    QVERIFY(QTest::qWaitForWindowExposed(&f.studio));
    f.panel.setCandidate(first == 0 ? 1 : 0);
    const QRect cell = table->visualItemRect(table->item(0, 2));
    QTest::mouseClick(table->viewport(), Qt::LeftButton, {},
                      cell.center());  // a view takes a double-click on the row it pressed
    QTest::mouseDClick(table->viewport(), Qt::LeftButton, {}, cell.center());
    QCOMPARE(f.panel.currentCandidate(), first);
    QVERIFY(samePose(f.document.scene().object->X_WB, run.poseAt(first, f.panel.currentStep())));
  }

  void stepChartsAreTheTracesNumbers() {
    Studio f;
    QVERIFY(f.ready);
    QVERIFY(f.sample(2));
    const DenoisingRun& run = *f.panel.run(0);
    f.panel.setCandidate(1);
    const ml::SampleTrace& trace = run.proposal.trace;
    f.studio.setStepChart(GuidanceStudio::StepChart::Distances);
    auto series = f.studio.stepSeries();
    QCOMPARE(series.size(), std::size_t(2));
    QCOMPARE(series[0].points.size(), std::size_t(11));  // x_T and 10 steps
    for (int s = 0; s <= 10; ++s) {
      QCOMPARE(series[0].points[static_cast<std::size_t>(s)].second, std::max(run.clearanceAt(1, s).gap * 1000, 0.01));
      QCOMPARE(series[1].points[static_cast<std::size_t>(s)].second,
               std::max(run.clearanceAt(1, s).penetration * 1000, 0.01));
    }
    // x_T is pure noise: far from where it ends (tens of centimetres at least from contact or deep inside)
    f.studio.setStepChart(GuidanceStudio::StepChart::StepSizes);
    series = f.studio.stepSeries();
    QCOMPARE(series.size(), std::size_t(3));
    QCOMPARE(series[0].points.size(), std::size_t(10));
    QCOMPARE(series[1].points.size(), std::size_t(5));  // the guided steps
    for (std::size_t s = 0; s < 10; ++s)
      QCOMPARE(series[0].points[s].second, std::max(trace.denoiseMoves[s][1] * 1000, 0.01));
    QCOMPARE(series[1].points[0].first, 1.0);
    QCOMPARE(series[1].points[0].second, std::max(trace.guidanceMoves[0][1] * 1000, 0.01));
    f.studio.setStepChart(GuidanceStudio::StepChart::Objective);
    series = f.studio.stepSeries();
    QCOMPARE(series.size(), std::size_t(1));
    QCOMPARE(series[0].points.size(), std::size_t(5));
    QCOMPARE(series[0].points[2].second, trace.J[4][1]);
  }

  void sweepGivesOneRunPerGamma() {
    Studio f;
    QVERIFY(f.ready);
    f.panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(3);
    f.panel.findChild<QSpinBox*>(QStringLiteral("sampler_steps"))->setValue(10);
    f.panel.findChild<QSpinBox*>(QStringLiteral("denoiseSeed"))->setValue(3);
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioGammas"))->setText(QStringLiteral("0, 0.1, 2"));
    QSignalSpy done(&f.studio, &GuidanceStudio::sweepDone);
    f.studio.findChild<QPushButton*>(QStringLiteral("studioSweep"))->click();
    QVERIFY(f.studio.isSweeping());
    QVERIFY(f.studio.waitIdle(180000));
    QCOMPARE(done.size(), 1);
    QCOMPARE(done.front().front().toBool(), true);
    QCOMPARE(f.studio.sweepRuns().size(), std::size_t(3));
    const double expected[] = {0, 0.1, 2};
    for (int k = 0; k < 3; ++k) {
      const DenoisingRun& run = *f.studio.sweepRuns()[static_cast<std::size_t>(k)];
      QCOMPARE(run.gamma(), expected[k]);
      const auto core = coreCandidates(f.document, 3, expected[k]);
      for (int c = 0; c < 3; ++c)
        QVERIFY(
            samePose(run.proposal.candidates[static_cast<std::size_t>(c)].sampled, core[static_cast<std::size_t>(c)]));
    }
    QVERIFY2(f.studio.findChild<QLabel*>(QStringLiteral("studioSweepInfo"))
                 ->text()
                 .startsWith(QStringLiteral("3 runs of 3 candidates, seed 3")),
             qPrintable(f.studio.findChild<QLabel*>(QStringLiteral("studioSweepInfo"))->text()));
    for (const auto& run : f.studio.sweepRuns()) QCOMPARE(run->options.sampling.guidanceEvery, 2);
    // a point loads its run into the panel, without a run B
    f.studio.loadSweepPoint(2);
    QCOMPARE(f.panel.run(0)->gamma(), 2.0);
    QVERIFY(!f.panel.run(1));
    QCOMPARE(f.panel.stepCount(), 10);
    QVERIFY(samePose(f.document.scene().object->X_WB, f.studio.sweepRuns()[2]->poseAt(0, 10)));
  }

  void sweepOverGammaAndN() {
    Studio f;
    QVERIFY(f.ready);
    f.panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(2);
    f.panel.findChild<QSpinBox*>(QStringLiteral("sampler_steps"))->setValue(10);
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioGammas"))->setText(QStringLiteral("0.1, 1"));
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioEvery"))->setText(QStringLiteral("1, 3"));
    f.studio.runSweep();
    QVERIFY(f.studio.waitIdle(180000));
    // every γ with every n, n outer
    QCOMPARE(f.studio.sweepRuns().size(), std::size_t(4));
    const double g[] = {0.1, 1, 0.1, 1};
    const int n[] = {1, 1, 3, 3};
    for (std::size_t k = 0; k < 4; ++k) {
      QCOMPARE(f.studio.sweepRuns()[k]->gamma(), g[k]);
      QCOMPARE(f.studio.sweepRuns()[k]->options.sampling.guidanceEvery, n[k]);
      // guided every n-th step as asked: 10 steps, every step (n = 1) or 4 of them (n = 3)
      int guided = 0;
      for (char c : f.studio.sweepRuns()[k]->proposal.trace.guided) guided += c ? 1 : 0;
      QCOMPARE(guided, n[k] == 1 ? 10 : 4);
    }
    f.studio.loadSweepPoint(3);
    QCOMPARE(f.panel.run(0)->options.sampling.guidanceEvery, 3);
    QVERIFY2(f.panel.summaryText().startsWith(
                 QStringLiteral("%1 of 2 candidates valid").arg(f.studio.sweepRuns()[3]->proposal.validCount)),
             qPrintable(f.panel.summaryText()));
    // too many or malformed: said, nothing started
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioEvery"))->setText(QStringLiteral("1, 0"));
    f.studio.runSweep();
    QVERIFY(!f.studio.isSweeping());
    QCOMPARE(f.studio.findChild<QLabel*>(QStringLiteral("studioSweepInfo"))->text(),
             QStringLiteral("n values: expected comma-separated whole numbers from 1 to 100, got \"0\""));
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioGammas"))
        ->setText(QStringLiteral("0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1"));
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioEvery"))->setText(QStringLiteral("1, 2, 3, 4"));
    f.studio.runSweep();
    QVERIFY(!f.studio.isSweeping());
    QCOMPARE(f.studio.findChild<QLabel*>(QStringLiteral("studioSweepInfo"))->text(),
             QStringLiteral("11 γ values × 4 values of n: at most 40 runs, sweep fewer"));
  }

  void gammaListsAreChecked() {
    std::vector<double> g;
    QString error;
    QVERIFY(GuidanceStudio::parseGammas(QStringLiteral(" 0, 0.5 ,1e-2"), g, &error));
    QCOMPARE(g, (std::vector<double>{0, 0.5, 0.01}));
    QVERIFY(!GuidanceStudio::parseGammas(QStringLiteral("0, x"), g, &error));
    QCOMPARE(error, QStringLiteral("γ values: expected comma-separated numbers ≥ 0, got \"x\""));
    QVERIFY(!GuidanceStudio::parseGammas(QStringLiteral("0.1, -1"), g, &error));
    QCOMPARE(error, QStringLiteral("γ values: expected comma-separated numbers ≥ 0, got \"-1\""));
    QVERIFY(!GuidanceStudio::parseGammas(QStringLiteral(" , "), g, &error));
    QCOMPARE(error, QStringLiteral("γ values: expected 1 to 20 numbers, got 0"));
    // the studio says it and starts nothing
    Studio f;
    QVERIFY(f.ready);
    f.studio.findChild<QLineEdit*>(QStringLiteral("studioGammas"))->setText(QStringLiteral("0, x"));
    f.studio.runSweep();
    QVERIFY(!f.studio.isSweeping());
    QCOMPARE(f.studio.findChild<QLabel*>(QStringLiteral("studioSweepInfo"))->text(),
             QStringLiteral("γ values: expected comma-separated numbers ≥ 0, got \"x\""));
  }

  void exportsTheRunAsSampleWritesIt() {
    Studio f;
    QVERIFY(f.ready);
    QString error;
    QVERIFY(!f.studio.exportRun(QStringLiteral("/tmp/never.json"), &error));
    QCOMPARE(error, QStringLiteral("no run to export: sample first"));
    QVERIFY(f.sample(3));
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("run.json"));
    QVERIFY2(f.studio.exportRun(path, &error), qPrintable(error));
    QFile file(path);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const QJsonObject j = QJsonDocument::fromJson(file.readAll()).object();
    const ml::Proposal& p = f.panel.run(0)->proposal;
    QCOMPARE(j["candidates"].toArray().size(), 3);
    QCOMPARE(j["valid_count"].toInt(), p.validCount);
    QCOMPARE(j["seed"].toInt(), 3);
    QCOMPARE(j["sampler"].toObject()["steps"].toInt(), 10);
    QCOMPARE(j["sampler"].toObject()["guidance"].toDouble(), 0.1);
    QCOMPARE(j["candidates"].toArray()[1].toObject()["valid"].toBool(), p.candidates[1].report.valid);
    QVERIFY(j["model"].toString().endsWith(QStringLiteral("models/all.pt")));
    // an unwritable place: refused, naming it
    QVERIFY(!f.studio.exportRun(QStringLiteral("/nonexistent/dir/run.json"), &error));
    QVERIFY2(error.contains(QStringLiteral("/nonexistent/dir/run.json")), qPrintable(error));
  }

  void cancelAndPlay() {
    Studio f;
    QVERIFY(f.ready);
    auto* cancel = f.panel.findChild<QPushButton*>(QStringLiteral("denoiseCancel"));
    QVERIFY(!cancel->isEnabled());
    f.panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(50);
    f.panel.sample();
    QVERIFY(f.panel.isBusy());
    QVERIFY(cancel->isEnabled());
    cancel->click();
    QVERIFY(f.panel.waitIdle(180000));
    QCOMPARE(f.panel.summaryText(), QStringLiteral("Sampling cancelled"));
    QVERIFY(!f.panel.run(0));
    // Play from the end starts at x_T and stops at the last step
    QVERIFY(f.sample(2));
    auto* play = f.panel.findChild<QPushButton*>(QStringLiteral("denoisePlay"));
    QVERIFY(play->isEnabled());
    QSignalSpy shown(&f.panel, &DenoisingPanel::stepShown);
    play->click();
    QVERIFY(f.panel.isPlaying());
    QCOMPARE(play->text(), QStringLiteral("Pause"));
    QVERIFY(app::processEventsUntil([&] { return !f.panel.isPlaying(); }, 60000));
    QCOMPARE(f.panel.currentStep(), 10);
    QCOMPARE(play->text(), QStringLiteral("Play"));
    QVERIFY(shown.size() >= 11);  // 0, 1, …, 10
    QCOMPARE(shown.first().front().toInt(), 0);
  }
};

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  TestGuidanceStudio t;
  return QTest::qExec(&t, argc, argv);
}

#include "test_guidance_studio.moc"
