// train / sample through the real binary: a small dataset folder, training with its log and checkpoint,
// Ctrl-C and an exact --resume, sampling with validity, trace and seeds, and the errors a user meets
// (wrong folder, unknown scene, truncated model, unavailable device, resume with other options).
#include <sys/resource.h>
#include <sys/stat.h>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <csignal>
#include <functional>

#include "cli/cli_runner.h"
#include "test_support.h"

using namespace poise::test;

namespace {

QJsonObject jsonFile(const QString& path) { return QJsonDocument::fromJson(fileBytes(path)).object(); }

const QStringList kTrainSmall = {"--epochs", "3", "--batch", "8", "--network-points", "64", "--seed", "2"};

}  // namespace

class TestCliMl : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString data_, model_;

  QString path(const QString& name) const { return dir_.filePath(name); }

  QStringList sampleArgs(const QString& model, const QString& out, const QString& seed) const {
    // the paper's sampler: these tests are about files, exit codes and messages, measured with it
    return {"sample",          "scenes/table.json",
            "--object",        "scenes/objects/cube.json",
            "--model",         model,
            "--count",         "4",
            "--steps",         "10",
            "--seed",          seed,
            "--scene-points",  "256",
            "--object-points", "256",
            "--preset",        "paper",
            "--out",           out};
  }

  // the candidates a sample run prints on stdout (its --out is written only when one is valid)
  QJsonArray sampled(const QString& model, const QString& seed) const {
    const Run r = runPoise(sampleArgs(model, path("sampled.json"), seed));
    const QJsonArray c = QJsonDocument::fromJson(r.out.toUtf8()).object()["candidates"].toArray();
    if ((r.code != 0 && r.code != 1) || c.size() != 4)
      qFatal("sample %s failed: %s", qPrintable(model), qPrintable(r.err));
    return c;
  }

 private Q_SLOTS:
  void initTestCase() {
    data_ = path("data");
    const Run r = runPoise({"dataset", "--scenes", "scenes/table.json,scenes/cantilever.json", "--object",
                            "scenes/objects/cube.json", "--per-scene", "8", "--unit-size", "8", "--scene-points", "256",
                            "--object-points", "256", "--out", data_});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    model_ = path("m.pt");
    const Run t =
        runPoise(QStringList{"train", "--data", data_, "--exclude-scene", "cantilever", "--out", model_} + kTrainSmall);
    QVERIFY2(t.code == 0, qPrintable(t.err));
    QVERIFY2(t.err.contains("train: 8 placements from 1 scene(s) (cantilever left out)"), qPrintable(t.err));
  }

  void trainingWritesModelLogAndCheckpoint() {
    QVERIFY(QFileInfo::exists(model_));
    QVERIFY(QFileInfo::exists(model_ + ".ckpt"));
    const QStringList log = lines(QString::fromUtf8(fileBytes(model_ + ".log.csv")));
    QCOMPARE(log.size(), 4);
    QCOMPARE(log[0], QString("epoch,loss,learning_rate,seconds"));
    QVERIFY(log[3].startsWith("3,"));
    // warm-up: the learning rate of epoch 1 is a fifth of the peak
    QCOMPARE(log[1].split(',')[2].toDouble(), 0.0002);
  }

  void snapshotsAreTheModelAfterTheirEpoch() {
    const QString m = path("snap.pt");
    const Run t = runPoise(
        QStringList{"train", "--data", data_, "--exclude-scene", "cantilever", "--snapshots", "1,3", "--out", m} +
        kTrainSmall);
    QVERIFY2(t.code == 0, qPrintable(t.err));
    QVERIFY(QFileInfo::exists(path("snap.epoch1.pt")));
    QVERIFY(QFileInfo::exists(path("snap.epoch3.pt")));
    // the last snapshot is the final model (same weights: the same samples); the first is another
    const QJsonArray final = sampled(m, "1");
    QCOMPARE(sampled(path("snap.epoch3.pt"), "1"), final);
    QVERIFY(sampled(path("snap.epoch1.pt"), "1") != final);
    const Run bad =
        runPoise(QStringList{"train", "--data", data_, "--snapshots", "2,4", "--out", path("bad.pt")} + kTrainSmall);
    QCOMPARE(bad.code, 2);
    QVERIFY2(bad.err.contains("--snapshots: expected comma-separated epochs in [1, 3], got \"4\""),
             qPrintable(bad.err));
  }

  // the model keeps the object its dataset placed; sampling or evaluating another object warns
  void aModelKnowsItsObject() {
    const Run info = runPoise({"model", "info", model_});
    QVERIFY2(info.code == 0, qPrintable(info.err));
    QCOMPARE(QJsonDocument::fromJson(info.out.toUtf8()).object()["metadata"].toObject()["object"].toString(),
             QString("cube"));
    const QString warning = "warning: " + model_ +
                            " was trained to place \"cube\", not \"plate\"; its placements of "
                            "another object are not meaningful (--object cube)\n";
    QStringList args = sampleArgs(model_, path("other.json"), "1");
    args[args.indexOf("scenes/objects/cube.json")] = "scenes/objects/plate.json";
    Run r = runPoise(args);
    QVERIFY2(r.code == 0 || r.code == 1, qPrintable(r.err));
    QVERIFY2(r.err.startsWith("sample: " + warning), qPrintable(r.err));
    r = runPoise(sampleArgs(model_, path("same.json"), "1"));
    QVERIFY2(!r.err.contains("warning"), qPrintable(r.err));
    r = runPoise({"evaluate", "scenes/table.json", "--object", "plate", "--model", model_, "--variations", "1",
                  "--count", "2", "--steps", "2", "--out", path("e.json")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.startsWith("evaluate: " + warning), qPrintable(r.err));
  }

  void sampleWritesValidatedCandidates() {
    const QString out = path("s.json"), trace = path("trace.json");
    // the shipped model: 1 of 4 valid for this seed, so --out and --trace are written (exit 1 writes neither)
    const Run r = runPoise(sampleArgs("all", out, "4") + QStringList{"--trace", trace});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(lines(r.err).last().startsWith("sample: 1 of 4 candidates valid; ") &&
                 lines(r.err).last().endsWith("; wrote " + trace + " and " + out),
             qPrintable(r.err));
    const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(jsonFile(out), r.code == 0 ? j : QJsonObject());  // --out only when one is valid
    const QJsonArray c = j["candidates"].toArray();
    QCOMPARE(c.size(), 4);
    for (const auto& v : c) {
      const QJsonObject o = v.toObject();
      QCOMPARE(o["pose"].toObject()["quaternion"].toArray().size(), 4);
      QVERIFY(o.contains("valid") && o.contains("penetration_free") && o.contains("stable"));
    }
    QCOMPARE(j["valid_count"].toInt() > 0, r.code == 0);
    QVERIFY(j["best"].isNull() == (j["valid_count"].toInt() == 0));
    QVERIFY(j["timing"].toObject()["per_batch_s"].toDouble() > 0);
    // the trace: 10 steps, t descending, guidance on every 2nd step starting with the first
    const QJsonObject t = jsonFile(trace);
    QCOMPARE(t["format"].toString(), QString("poise-sampling-trace"));
    const QJsonArray steps = t["steps"].toArray();
    QCOMPARE(steps.size(), 10);
    QCOMPARE(t["start"].toArray().size(), 4);
    for (int s = 0; s < 10; ++s) {
      const QJsonObject step = steps[s].toObject();
      QCOMPARE(step["guided"].toBool(), s % 2 == 0);
      QCOMPARE(step.contains("J"), s % 2 == 0);
      QCOMPARE(step["poses"].toArray().size(), 4);
      if (s > 0) QVERIFY(step["t"].toInt() < steps[s - 1].toObject()["t"].toInt());
    }
    QCOMPARE(steps[9].toObject()["t"].toInt(), 10);  // 10 of the 100 steps: 100, 90, …, 10
    // the final trace poses are the candidates
    const QJsonArray last = steps[9].toObject()["poses"].toArray()[0].toArray();
    const QJsonArray position = c[0].toObject()["pose"].toObject()["position"].toArray();
    for (int k = 0; k < 3; ++k) QCOMPARE(last[k].toDouble(), position[k].toDouble());
  }

  // the default is the poise preset; --preset paper the paper's; --set and --config over them; the output's
  // "sampler" object is a --config file that gives the same run again
  void presetsAreWholeConfigurations() {
    const QStringList args{"sample",   "scenes/table.json",
                           "--object", "scenes/objects/cube.json",
                           "--model",  "models/all.pt",
                           "--count",  "3",
                           "--steps",  "10",
                           "--seed",   "2"};
    const Run poise = runPoise(args + QStringList{"--out", path("poise.json")});
    QCOMPARE(poise.code, 0);  // the shipped model with the corrections: every candidate valid here
    const QJsonObject a = jsonFile(path("poise.json"));
    QCOMPARE(a["valid_count"].toInt(), 3);
    const QJsonObject s = a["sampler"].toObject();
    QCOMPARE(s["preset"].toString(), QString("poise"));
    QCOMPARE(s["changed"].toArray(), QJsonArray{"steps"});  // --steps 10 (the preset: 50)
    QCOMPARE(s["steps"].toInt(), 10);
    QCOMPARE(s["guidance"].toDouble(), 0.03);
    QCOMPARE(s["guide_on"].toString(), QString("estimate"));
    QCOMPARE(s["penetration_weight"].toDouble(), 10.0);
    QCOMPARE(s["lateral_sigma"].toDouble(), 0.5);
    QCOMPARE(s["contact_gate"].toDouble(), 0.2);
    QCOMPARE(s["drop_gate"].toDouble(), 3.0);
    for (const char* step : {"contact_step", "level_step", "support_step", "load_step"})
      QCOMPARE(s[step].toDouble(), 1.0);
    QCOMPARE(s.size(), 2 + 26);  // preset, changed and every setting
    // the saved settings reproduce the run
    const Run again =
        runPoise({"sample", "scenes/table.json", "--object", "scenes/objects/cube.json", "--model", "models/all.pt",
                  "--count", "3", "--seed", "2", "--config", path("poise.json"), "--out", path("again.json")});
    QCOMPARE(again.code, 0);
    QCOMPARE(jsonFile(path("again.json"))["candidates"], a["candidates"]);
    QCOMPARE(jsonFile(path("again.json"))["sampler"], a["sampler"]);
    // the paper's method: γ 0.1 on the sample, nothing beyond the paper
    const Run paper = runPoise(args + QStringList{"--preset", "paper", "--out", path("paper.json")});
    QVERIFY2(paper.code == 0 || paper.code == 1, qPrintable(paper.err));
    const QJsonObject p = QJsonDocument::fromJson(paper.out.toUtf8()).object()["sampler"].toObject();
    QCOMPARE(p["preset"].toString(), QString("paper"));
    QCOMPARE(p["guidance"].toDouble(), 0.1);
    QCOMPARE(p["guide_on"].toString(), QString("sample"));
    QCOMPARE(p["lateral_sigma"].toDouble(), 0.25);
    for (const char* key : {"penetration_weight", "lateral_weight", "contact_step", "drop_gate", "level_step",
                            "support_step", "load_step"}) {
      QCOMPARE(p[key].toDouble(), 0.0);
    }
    QVERIFY(QJsonDocument::fromJson(paper.out.toUtf8()).object()["candidates"] != a["candidates"]);
    // --set over the preset, a config file of its own over the preset it names
    const Run set =
        runPoise(args + QStringList{"--set", "lateral_weight=0", "--set", "guidance=0", "--out", path("set.json")});
    QVERIFY2(set.code == 0 || set.code == 1, qPrintable(set.err));
    const QJsonObject c = QJsonDocument::fromJson(set.out.toUtf8()).object()["sampler"].toObject();
    QCOMPARE(c["changed"].toArray(), (QJsonArray{"steps", "guidance", "lateral_weight"}));
    QCOMPARE(c["contact_step"].toDouble(), 1.0);
    QFile own(path("mine.json"));
    QVERIFY(own.open(QIODevice::WriteOnly));
    own.write("{\"format\": \"poise-sampler-config\", \"preset\": \"paper\", \"guidance\": 0.2}\n");
    own.close();
    const Run mine = runPoise(args + QStringList{"--config", path("mine.json"), "--out", path("mine-out.json")});
    QVERIFY2(mine.code == 0 || mine.code == 1, qPrintable(mine.err));
    const QJsonObject m = QJsonDocument::fromJson(mine.out.toUtf8()).object()["sampler"].toObject();
    QCOMPARE(m["preset"].toString(), QString("paper"));
    QCOMPARE(m["guidance"].toDouble(), 0.2);
    QCOMPARE(m["changed"].toArray(), (QJsonArray{"steps", "guidance"}));
  }

  // γ = 0 with the corrections held: no gradient step, yet the candidates are corrected onto their support
  void theCorrectionsActWithoutGuidance() {
    const QStringList args{"sample",     "scenes/table.json",
                           "--object",   "scenes/objects/cube.json",
                           "--model",    "models/all.pt",
                           "--count",    "3",
                           "--steps",    "10",
                           "--seed",     "2",
                           "--guidance", "0"};
    const Run held = runPoise(args + QStringList{"--trace", path("held-trace.json"), "--out", path("held.json")});
    QCOMPARE(held.code, 0);
    QCOMPARE(jsonFile(path("held.json"))["valid_count"].toInt(), 3);
    // the guided steps count back from the last; they move the candidates (the corrections), with J recorded
    const QJsonArray steps = jsonFile(path("held-trace.json"))["steps"].toArray();
    QVERIFY(steps[9].toObject()["guided"].toBool() && !steps[8].toObject()["guided"].toBool());
    QVERIFY(steps[9].toObject().contains("J"));
    double moved = 0;
    for (const auto& v : steps[9].toObject()["guidance_move_m"].toArray()) moved += v.toDouble();
    QVERIFY(moved > 0);
    // the network alone (the paper's preset at γ = 0): none of that
    const Run alone = runPoise(
        args + QStringList{"--preset", "paper", "--trace", path("alone-trace.json"), "--out", path("alone.json")});
    QVERIFY2(alone.code == 0 || alone.code == 1, qPrintable(alone.err));
    QVERIFY(QJsonDocument::fromJson(alone.out.toUtf8()).object()["candidates"] !=
            jsonFile(path("held.json"))["candidates"]);
    for (const auto& step : jsonFile(path("alone-trace.json"))["steps"].toArray())
      QVERIFY(!step.toObject()["guided"].toBool());
  }

  // beyond the paper: --settle moves each candidate along gravity only, and validates it there
  void sampleSettlesAlongGravity() {
    const QString plain = path("plain.json"), settled = path("settled.json");
    const QStringList args{"sample",   "scenes/table.json",
                           "--object", "scenes/objects/cube.json",
                           "--model",  "models/all.pt",
                           "--count",  "4",
                           "--seed",   "2",
                           "--preset", "paper"};  // settling's work
    const Run p = runPoise(args + QStringList{"--out", plain});
    QVERIFY2(p.code == 0 || p.code == 1, qPrintable(p.err));
    const Run r = runPoise(args + QStringList{"--settle", "--out", settled});
    QVERIFY2(r.code == 0 || r.code == 1, qPrintable(r.err));
    const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object(),
                      unsettled = QJsonDocument::fromJson(p.out.toUtf8()).object();
    QCOMPARE(j["settle"].toObject()["max_shift_m"].toDouble(), 0.1);
    QVERIFY(unsettled["settle"].isNull());
    const QJsonArray sampledCandidates = unsettled["candidates"].toArray(), c = j["candidates"].toArray();
    QCOMPARE(c.size(), 4);
    int moved = 0, levelledCount = 0;
    for (int i = 0; i < 4; ++i) {
      const QJsonObject o = c[i].toObject(), info = o["settle"].toObject();
      // the sampled pose is the one `sample` gives without --settle
      QCOMPARE(o["sampled_pose"], sampledCandidates[i].toObject()["pose"]);
      const QJsonArray p = o["pose"].toObject()["position"].toArray(),
                       q = o["sampled_pose"].toObject()["position"].toArray();
      QVERIFY(std::abs(p[2].toDouble() - (q[2].toDouble() + info["shift_m"].toDouble())) < 1e-12);
      const double levelled = info["levelled_deg"].toDouble();
      QVERIFY(levelled >= 0 && levelled <= 10);
      if (levelled == 0) {  // straight down or up only
        QCOMPARE(o["pose"].toObject()["quaternion"], o["sampled_pose"].toObject()["quaternion"]);
        QCOMPARE(p[0].toDouble(), q[0].toDouble());
        QCOMPARE(p[1].toDouble(), q[1].toDouble());
      } else {  // turned by that angle about a contact point
        // the angle between unit quaternions a, b: 2 acos |a·b|
        const QJsonArray a = o["pose"].toObject()["quaternion"].toArray(),
                         b = o["sampled_pose"].toObject()["quaternion"].toArray();
        double dot = 0;
        for (int k = 0; k < 4; ++k) dot += a[k].toDouble() * b[k].toDouble();
        const double turned = 2 * std::acos(std::min(1.0, std::abs(dot)));
        QVERIFY2(std::abs(turned * 180 / M_PI - levelled) < 1e-6, qPrintable(QString::number(turned * 180 / M_PI)));
        ++levelledCount;
      }
      if (info["settled"].toBool()) {
        ++moved;
        QCOMPARE(info["resting_on"].toString(), QString("top"));
        QVERIFY(std::abs(info["shift_m"].toDouble()) <= 0.1);
        QVERIFY(o["penetration_free"].toBool() && o["in_contact"].toBool());
        // resting on the 1.26 m cube's face or edge: the centre at least half the edge above the top (z = 2.3)
        QVERIFY(p[2].toDouble() > 2.3 + std::cbrt(2.0) / 2 - 1e-9);
      } else {
        QVERIFY(info["resting_on"].isNull());
        QCOMPARE(info["shift_m"].toDouble(), 0.0);
      }
    }
    QVERIFY(moved > 0);
    QVERIFY(levelledCount > 0);  // all.pt's candidates come out tilted by a few degrees
    QCOMPARE(j["settle"].toObject()["max_tilt_deg"].toDouble(), 10.0);
    QVERIFY(j["timing"].toObject().contains("settle_s"));
    const Run bad = runPoise(args + QStringList{"--settle", "--settle-max", "-1", "--out", path("bad.json")});
    QCOMPARE(bad.code, 2);
    QCOMPARE(bad.err.trimmed(), QString("poise sample: --settle-max: expected a number in [0, 1000], got -1"));
    QVERIFY(!QFile::exists(path("bad.json")));
    // checked without --settle too
    const Run tilt = runPoise(args + QStringList{"--settle-tilt", "100", "--out", path("bad.json")});
    QCOMPARE(tilt.code, 2);
    QCOMPARE(tilt.err.trimmed(), QString("poise sample: --settle-tilt: expected a number in [0, 90], got 100"));
  }

  void sameSeedSameCandidates() {
    const QJsonArray a = sampled(model_, "9");
    QCOMPARE(sampled(model_, "9"), a);
    QVERIFY(sampled(model_, "10") != a);
  }

  void ctrlCStopsAndResumeContinuesExactly() {
    // uninterrupted reference
    const QString ref = path("ref.pt");
    const QStringList longer = {"--data", data_, "--epochs",           "40", "--batch", "4", "--network-points", "64",
                                "--seed", "5",   "--checkpoint-every", "0"};
    Run r = runPoise(QStringList{"train"} + longer + QStringList{"--out", ref});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    // the same run, interrupted once a few epochs are logged
    const QString cut = path("cut.pt");
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            QStringList{"--no-gui", "train"} + longer + QStringList{"--out", cut});
    QVERIFY(p.waitForStarted());
    QElapsedTimer clock;
    clock.start();
    while (lines(QString::fromUtf8(fileBytes(cut + ".log.csv"))).size() < 4 && clock.elapsed() < 600000)
      QTest::qWait(20);
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(-1));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QCOMPARE(p.exitCode(), 1);
    QVERIFY2(err.contains("; continue with --resume " + cut + ".ckpt"), qPrintable(err));
    QVERIFY(!QFileInfo::exists(cut));
    const int done = lines(QString::fromUtf8(fileBytes(cut + ".log.csv"))).size() - 1;
    QVERIFY2(done >= 3 && done < 40, qPrintable(QString::number(done)));
    r = runPoise(QStringList{"train"} + longer + QStringList{"--resume", cut + ".ckpt", "--out", cut});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    // same losses epoch by epoch (the time column aside) and the same samples
    const auto losses = [&](const QString& f) {
      QStringList out;
      for (const QString& line : lines(QString::fromUtf8(fileBytes(f + ".log.csv")))) out << line.section(',', 0, 2);
      return out;
    };
    QCOMPARE(losses(cut), losses(ref));
    QCOMPARE(sampled(cut, "1"), sampled(ref, "1"));
    // SIGKILL (no handler runs): with --checkpoint-minutes 0 every epoch leaves a checkpoint, and the resumed
    // run ends where the uninterrupted one did
    const QString killed = path("killed.pt");
    const QStringList everyEpoch = longer + QStringList{"--checkpoint-minutes", "0"};
    QProcess k;
    k.setWorkingDirectory(POISE_SOURCE_DIR);
    k.start(qEnvironmentVariable("POISE_BINARY"),
            QStringList{"--no-gui", "train"} + everyEpoch + QStringList{"--out", killed});
    QVERIFY(k.waitForStarted());
    clock.restart();
    while (lines(QString::fromUtf8(fileBytes(killed + ".log.csv"))).size() < 4 && clock.elapsed() < 600000)
      QTest::qWait(20);
    ::kill(static_cast<pid_t>(k.processId()), SIGKILL);
    QVERIFY(k.waitForFinished(-1));
    QVERIFY(QFileInfo::exists(killed + ".ckpt"));
    QVERIFY(!QFileInfo::exists(killed));
    r = runPoise(QStringList{"train"} + everyEpoch + QStringList{"--resume", killed + ".ckpt", "--out", killed});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.startsWith(
                 "train: 16 placements from 2 scene(s), 1489281 parameters, 40 epochs on cpu, resuming after epoch "),
             qPrintable(r.err));
    QCOMPARE(losses(killed), losses(ref));
    // resuming with other options is refused, naming the option
    r = runPoise(QStringList{"train", "--data", data_, "--epochs", "41", "--batch", "4", "--seed", "5", "--resume",
                             cut + ".ckpt", "--out", path("other.pt")});
    QCOMPARE(r.code, 2);
    // the message is all stderr holds: the training banner comes only once the checkpoint is accepted
    QCOMPARE(r.err, cut +
                        ".ckpt: was trained with epochs = 40, this run asks for 41; resume with the same "
                        "training options\n");
  }

  void userErrors() {
    Run r = runPoise({"train", "--data", path("nothing"), "--out", path("x.pt")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), path("nothing") + "/manifest.json: not found: " + path("nothing") +
                                  " is not a dataset folder (make one with `poise --no-gui dataset`)");
    r = runPoise({"train", "--data", data_, "--exclude-scene", "shelf", "--out", path("x.pt")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise train: --exclude-scene: the dataset has no scene \"shelf\" (it has "
                                      "table, cantilever)"));
    // a truncated model file
    const QByteArray bytes = fileBytes(model_);
    QFile cut(path("cut-model.pt"));
    QVERIFY(cut.open(QIODevice::WriteOnly));
    cut.write(bytes.left(bytes.size() / 3));
    cut.close();
    r = runPoise(sampleArgs(path("cut-model.pt"), path("x.json"), "0"));
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), path("cut-model.pt") +
                                  ": is truncated or corrupted (not a readable model archive); "
                                  "re-train or copy it again");
    QVERIFY(!QFileInfo::exists(path("x.json")));
    r = runPoise(sampleArgs(path("missing.pt"), path("x.json"), "0"));
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith(path("missing.pt") + ": "), qPrintable(r.err));
    r = runPoise(sampleArgs(model_, path("x.json"), "0") + QStringList{"--device", "tpu"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --device: unknown device \"tpu\"; expected cpu or cuda"));
    // the sampler's settings: unknown keys with the nearest, values out of range, the rules between fields
    QStringList plain = sampleArgs(model_, path("x.json"), "0");
    plain.removeAt(plain.indexOf("--preset") + 1);
    plain.removeAt(plain.indexOf("--preset"));
    QVERIFY(!plain.contains("--preset"));
    r = runPoise(plain + QStringList{"--set", "contact_stp=1"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --set \"contact_stp\": no such sampler setting; did you mean "
                                      "\"contact_step\"? (every setting: poise --no-gui sample --help)"));
    r = runPoise(plain + QStringList{"--set", "guide_on=x0"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --set guide_on = x0: expected sample or estimate"));
    r = runPoise(plain + QStringList{"--set", "contact_step=2"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --set contact_step = 2: expected a value in [0, 1]"));
    r = runPoise(plain + QStringList{"--set", "eta"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --set eta: expected KEY=VALUE, e.g. --set contact_step=0.5"));
    r = runPoise(plain + QStringList{"--set", "steps=8"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --steps and --set steps=8: the same setting twice; give one"));
    r = runPoise(plain + QStringList{"--guidance", "-1"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --guidance -1: expected a value in [0, 1000000]"));
    r = runPoise(plain + QStringList{"--preset", "fancy"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --preset: preset \"fancy\": unknown; the presets are \"poise\" "
                                      "(the default, the best measured) and \"paper\" (the paper's method)"));
    r = runPoise(plain + QStringList{"--preset", "paper", "--set", "guidance_iterations=3"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(),
             QString("poise sample: sampler settings: guidance_iterations = 3: the paper's step on the "
                     "sample is one step; set guide_on = estimate (or guidance_iterations = 1)"));
    // each correction moves the network's estimate
    for (const QString step : {"contact_step", "level_step", "support_step", "load_step"}) {
      r = runPoise(plain + QStringList{"--preset", "paper", "--set", step + "=1"});
      QCOMPARE(r.code, 2);
      QCOMPARE(r.err.trimmed(), "poise sample: sampler settings: " + step +
                                    " = 1: the corrections move the network's "
                                    "clean estimate; set guide_on = estimate (or " +
                                    step + " = 0)");
    }
    r = runPoise(plain + QStringList{"--set", "guide_on=sample"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith("poise sample: sampler settings: contact_step = 1: the corrections"), qPrintable(r.err));
    r = runPoise(plain + QStringList{"--set", "contact_step=0"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: sampler settings: drop_gate = 3: the drop is part of the contact "
                                      "step; set contact_step above 0 (or drop_gate = 0)"));
    // a --config file: its errors name it; its preset and --preset must agree
    const QString config = path("config.json");
    const auto writeConfig = [&config](const QByteArray& text) {
      QFile f(config);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write(text);
    };
    writeConfig("{\"preset\": \"paper\", \"d_max\": -1}");
    r = runPoise(plain + QStringList{"--config", config});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), config + ": d_max = -1: expected a value in [1e-06, 1000] m");
    writeConfig("{\"preset\": \"paper\"}");
    r = runPoise(plain + QStringList{"--config", config, "--preset", "poise"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), "poise sample: --config " + config +
                                  ": its preset is \"paper\", --preset says \"poise\"; "
                                  "give one of them");
    writeConfig("{\"preset\": ");
    r = runPoise(plain + QStringList{"--config", config});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith(config + ": not valid JSON") && !r.err.contains("json.exception"), qPrintable(r.err));
    r = runPoise(plain + QStringList{"--config", path("no-such.json")});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith(path("no-such.json") + ": cannot read"), qPrintable(r.err));
    // more steps than the model's diffusion has: an error, not a silent cap that the output would misreport
    QStringList manySteps = sampleArgs(model_, path("x.json"), "0");
    manySteps[manySteps.indexOf("--steps") + 1] = "100000";
    r = runPoise(manySteps);
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), "poise sample: steps = 100000: " + model_ +
                                  " was trained with 100 diffusion steps; sample with at most 100");
    QVERIFY(!QFileInfo::exists(path("x.json")));
  }

  // the fuzzer's damaged archive (LibTorch leaked on it, a third-party leak the hardening run suppresses):
  // an error naming the file
  void fuzzedModelArchiveIsAnInputError() {
    const QByteArray archive = fileBytes(QString(POISE_SOURCE_DIR) + "/tests/data/fuzz/model-archive-leak.bin").mid(1);
    QVERIFY(archive.startsWith("PK"));
    QFile f(path("fuzzed.pt"));
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(archive);
    f.close();
    const Run r = runPoise({"model", "info", path("fuzzed.pt")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, path("fuzzed.pt") +
                        ": is truncated or corrupted (not a readable model archive); re-train or copy it again\n");
  }

  // a model file damaged in its weights or its header is refused, naming the file (exit 2); an earlier
  // format without the checksum is converted by `model upgrade` into a file that samples the same
  void damagedModelFilesAreRefused() {
    const QByteArray bytes = fileBytes(model_);
    auto damaged = [&](const QString& name, const std::function<void(QByteArray&)>& edit) {
      QByteArray b = bytes;
      edit(b);
      QFile f(path(name));
      if (!f.open(QIODevice::WriteOnly)) qFatal("cannot write %s", qPrintable(path(name)));
      f.write(b);
      return path(name);
    };
    auto replace = [](QByteArray& b, const QByteArray& from, const QByteArray& to) {
      QCOMPARE(b.count(from), 1);
      b.replace(from, to);
    };
    // one flipped bit in the middle of the file: inside the weights
    const QString flipped =
        damaged("flipped.pt", [](QByteArray& b) { b[b.size() / 2] = char(b[b.size() / 2] ^ 0x01); });
    Run r = runPoise({"model", "info", flipped});
    QCOMPARE(r.code, 2);
    QVERIFY2(QRegularExpression("^" + QRegularExpression::escape(flipped) +
                                ": weights are corrupted \\(checksum [0-9a-f]{16}, the header says [0-9a-f]{16}\\); "
                                "re-train or copy the file again\n$")
                 .match(r.err)
                 .hasMatch(),
             qPrintable(r.err));
    r = runPoise(sampleArgs(flipped, path("x.json"), "0"));
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith(flipped + ": weights are corrupted"), qPrintable(r.err));
    // a header whose configuration does not fit the weights
    const QString latent =
        damaged("latent.pt", [&](QByteArray& b) { replace(b, "\"latent\":1024", "\"latent\":1924"); });
    r = runPoise({"model", "info", latent});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, latent +
                        ": weights do not match its configuration: /config gives encoder.p2.weight the shape "
                        "[1924, 512], the file holds [1024, 512]; the header is damaged: re-train or copy the file "
                        "again\n");
    const QString denoiser =
        damaged("uoet.pt", [&](QByteArray& b) { replace(b, "\"denoiser\":\"unet\"", "\"denoiser\":\"uoet\""); });
    r = runPoise(sampleArgs(denoiser, path("x.json"), "0"));
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, denoiser +
                        ": /config/denoiser: \"uoet\" is not \"unet\" or \"mlp\"; the header is damaged: "
                        "re-train or copy the file again\n");
    const QString huge = damaged("huge.pt", [&](QByteArray& b) { replace(b, "\"latent\":1024", "\"latent\":9999"); });
    r = runPoise({"model", "info", huge});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, huge +
                        ": /config/latent: 9999 is out of range (1 to 4096); the header is damaged: re-train or "
                        "copy the file again\n");
    QVERIFY(!QFileInfo::exists(path("x.json")));
    // format 2 (no checksum): refused with the conversion to run, which gives a file that samples the same
    const QString old = damaged("old.pt", [&](QByteArray& b) {
      replace(b, "\"version\":4", "\"version\":2");
      replace(b, "\"weights_fnv1a64\"", "\"weights_unknown\"");
    });
    r = runPoise(sampleArgs(old, path("x.json"), "0"));
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, old +
                        ": has model format version 2 (weights without a checksum); convert it once with `poise "
                        "--no-gui model upgrade " +
                        old + " --out NEW.pt`\n");
    r = runPoise({"model", "upgrade", old, "--out", old});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(r.err, "wrote " + old + " (model format version 4)\n");
    r = runPoise({"model", "info", old});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QJsonObject info = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(info["format_version"].toInt(), 4);
    QCOMPARE(info["weights_verified"].toBool(), true);
    QCOMPARE(info["metadata"].toObject()["epochs"].toInt(), 3);
    QCOMPARE(info["config"].toObject()["latent"].toInt(), 1024);
    QCOMPARE(sampled(old, "6"), sampled(model_, "6"));
    // the header is checked as a whole: a changed value that fits the weights (T = 900 steps) is found
    const QString steps =
        damaged("steps.pt", [&](QByteArray& b) { replace(b, "\"time_steps\":100", "\"time_steps\":900"); });
    r = runPoise({"model", "info", steps});
    QCOMPARE(r.code, 2);
    QVERIFY2(
        QRegularExpression("^" + QRegularExpression::escape(steps) +
                           ": has a corrupted header \\(checksum [0-9a-f]{16}, the header says [0-9a-f]{16}\\): its "
                           "configuration or metadata changed; re-train or copy the file again\n$")
            .match(r.err)
            .hasMatch(),
        qPrintable(r.err));
    r = runPoise(sampleArgs(steps, path("x.json"), "0"));
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith(steps + ": has a corrupted header"), qPrintable(r.err));
    // format 3 (no header checksum) is converted like format 2
    const QString three = damaged("three.pt", [&](QByteArray& b) {
      replace(b, "\"version\":4", "\"version\":3");
      replace(b, "\"header_fnv1a64\"", "\"header_unknown\"");
    });
    r = runPoise({"model", "info", three});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, three +
                        ": has model format version 3 (a header without a checksum); convert it once with `poise "
                        "--no-gui model upgrade " +
                        three + " --out NEW.pt`\n");
    r = runPoise({"model", "upgrade", three, "--out", path("three-upgraded.pt")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(sampled(path("three-upgraded.pt"), "6"), sampled(model_, "6"));
  }

  // train refuses, before training, every output inside the dataset it reads, and a pipe: nothing written
  void trainNeverWritesIntoItsDataset() {
    const QMap<QString, QByteArray> before = datasetContents(data_);
    const QStringList outside = QDir(dir_.path()).entryList(QDir::Files);
    for (const auto& [option, file] : {std::pair<QString, QString>{"--out", "placements.csv"},
                                       {"--log", "manifest.json"},
                                       {"--log", "config.json"},
                                       {"--checkpoint", "object.ply"}}) {
      QStringList args{"train", "--data", data_, "--out", path("in.pt"), "--epochs", "1", "--network-points", "64"};
      if (option == "--out")
        args[args.indexOf("--out") + 1] = data_ + "/" + file;
      else
        args += QStringList{option, data_ + "/" + file};
      const Run r = runPoise(args);
      QCOMPARE(r.code, 2);
      const QString target = data_ + "/" + file;
      const QString expected = file == "placements.csv"
                                   ? target + ": cannot write: it is inside " + data_ +
                                         ", a folder this command reads; writing there would change that input. "
                                         "Choose another output path.\n"
                                   : target +
                                         ": cannot write: it is an input of this command; writing it would "
                                         "replace that input. Choose another output path.\n";
      QCOMPARE(r.err, expected);
    }
    QCOMPARE(datasetContents(data_), before);
    QCOMPARE(QDir(dir_.path()).entryList(QDir::Files), outside);
    // a pipe as --out is refused before the first epoch: no log, no checkpoint
    const QString fifo = path("fifo.pt");
    QVERIFY(::mkfifo(fifo.toLocal8Bit().constData(), 0600) == 0);
    const Run r = runPoise({"train", "--data", data_, "--out", fifo, "--epochs", "1", "--network-points", "64"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err,
             fifo + ": cannot write: it is a pipe; outputs are written to regular files only. Give a file path.\n");
    QVERIFY(!QFileInfo::exists(fifo + ".log.csv") && !QFileInfo::exists(fifo + ".ckpt"));
    QVERIFY(QFile::remove(fifo));
  }

  // a damaged dataset is named in the user's words, never with the JSON library's exception text
  void damagedDatasetFilesAreNamedPlainly() {
    QTemporaryDir copy;
    const QString d = copy.filePath("d");
    QVERIFY(QDir().mkpath(d));
    for (const QString& f : QDir(data_).entryList(QDir::Files)) QVERIFY(QFile::copy(data_ + "/" + f, d + "/" + f));
    QVERIFY(QDir().mkpath(d + "/scenes"));
    for (const QString& s : QDir(data_ + "/scenes").entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
      QVERIFY(QDir().mkpath(d + "/scenes/" + s));
      for (const QString& f : QDir(data_ + "/scenes/" + s).entryList(QDir::Files)) {
        QVERIFY(QFile::copy(data_ + "/scenes/" + s + "/" + f, d + "/scenes/" + s + "/" + f));
      }
    }
    const QByteArray manifest = fileBytes(d + "/manifest.json");
    QFile::remove(d + "/manifest.json");
    {
      QFile f(d + "/manifest.json");
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write(manifest.left(40));
    }
    Run r = runPoise({"train", "--data", d, "--out", copy.filePath("m.pt"), "--epochs", "1"});
    QCOMPARE(r.code, 2);
    QVERIFY2(!r.err.contains("json.exception"), qPrintable(r.err));
    QVERIFY2(
        QRegularExpression("^" + QRegularExpression::escape(d) +
                           "/manifest.json: not valid JSON: syntax error at line \\d+, column \\d+ \\(.+\\); remake "
                           "the dataset with `poise --no-gui dataset`\n$")
            .match(r.err)
            .hasMatch(),
        qPrintable(r.err));
    QFile::remove(d + "/manifest.json");
    QVERIFY(QFile::copy(data_ + "/manifest.json", d + "/manifest.json"));
    QByteArray placements = fileBytes(d + "/placements.jsonl");
    const int second = placements.indexOf('\n') + 1;
    placements.replace(second, placements.indexOf('\n', second) - second, "{\"scene\": 5}");
    QFile::remove(d + "/placements.jsonl");
    {
      QFile f(d + "/placements.jsonl");
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write(placements);
    }
    r = runPoise({"train", "--data", d, "--out", copy.filePath("m.pt"), "--epochs", "1"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, d + "/placements.jsonl: line 2: expected a string, got a number\n");
  }

  // a batch beyond this machine's memory (--raise-limits lets one ask) is one plain line, no C++ stack
  // (8 GB of address space for the process stands for a machine without the memory: the first batch tensor fails)
  void aBatchBeyondMemoryIsOnePlainLine() {
    if (POISE_TEST_ASAN) QSKIP("an AddressSanitizer build cannot start in 8 GB of address space");
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.setChildProcessModifier([] {
      const rlimit memory{8000ull << 20, 8000ull << 20};
      ::setrlimit(RLIMIT_AS, &memory);
    });
    p.start(qEnvironmentVariable("POISE_BINARY"), {"--no-gui", "sample", "table", "--model", "all", "--count", "100000",
                                                   "--raise-limits", "--out", path("never.json")});
    QVERIFY(p.waitForFinished(-1));
    const Run r{p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()),
                QString::fromUtf8(p.readAllStandardError())};
    QCOMPARE(r.code, 1);
    QCOMPARE(lines(r.err).size(), 1);
    QVERIFY2(
        QRegularExpression("^poise sample: failed: not enough memory: LibTorch could not allocate [0-9.]+ [kMGT]?B "
                           "\\(Cannot allocate memory\\); lower --count or the number of points\n$")
            .match(r.err)
            .hasMatch(),
        qPrintable(r.err));
    QVERIFY(!QFileInfo::exists(path("never.json")));
  }

  // nothing valid (one denoising step of a 3-epoch model) is exit 1: the old --out is kept, the
  // candidates are on stdout
  void aFailedSampleKeepsTheOldOutput() {
    const QString out = path("kept.json");
    QFile f(out);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("previous result\n");
    f.close();
    QStringList args = sampleArgs(model_, out, "1");
    args[args.indexOf("--steps") + 1] = "1";
    Run r = runPoise(args);
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.endsWith("none valid: the candidates are on stdout, " + out + " was not written\n"),
             qPrintable(r.err));
    // nor its trace: exit 1 writes nothing
    r = runPoise(args + QStringList{"--trace", path("kept-trace.json")});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.endsWith("none valid: the candidates are on stdout, " + out + " and " + path("kept-trace.json") +
                            " were not written\n"),
             qPrintable(r.err));
    QVERIFY(!QFileInfo::exists(path("kept-trace.json")));
    QCOMPARE(QJsonDocument::fromJson(r.out.toUtf8()).object()["candidates"].toArray().size(), 4);
    QCOMPARE(fileBytes(out), QByteArray("previous result\n"));
  }

  void cudaIsAClearErrorWithoutIt() {
    const Run r = runPoise(sampleArgs(model_, path("x.json"), "0") + QStringList{"--device", "cuda"});
    if (r.code == 0 || r.code == 1) QSKIP("this LibTorch has CUDA and a GPU is visible");
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise sample: --device: device \"cuda\" is not available: this Poise's LibTorch "
                                      "has no CUDA support or no GPU is visible; use --device cpu"));
  }
};

QTEST_GUILESS_MAIN(TestCliMl)
#include "test_cli_ml.moc"
