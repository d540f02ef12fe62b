// serve: JSON-lines requests through the real binary — answers in order, the same verdicts as the one-shot
// commands, every malformed or hostile request answered with an error while the server goes on; and the
// Python example client run as a user would.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "cli_runner.h"
#include "test_support.h"

using namespace poise::test;

namespace {
const QString kCubeZ = QString::number(2.3 + std::cbrt(2.0) / 2, 'g', 17);

// runs `poise --no-gui serve` over `requests` (one per line) and returns its answer lines and stderr
struct Served {
  int code = -1;
  QList<QJsonObject> answers;
  QStringList raw;
  QString err;
};
Served serve(const QByteArray& requests, const QStringList& options = {}) {
  QProcess p;
  p.setWorkingDirectory(POISE_SOURCE_DIR);
  p.start(qEnvironmentVariable("POISE_BINARY"), QStringList{"--no-gui", "serve"} + options);
  if (!p.waitForStarted(-1)) return {};
  p.write(requests);
  p.closeWriteChannel();
  if (!p.waitForFinished(-1)) return {};
  Served s;
  s.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2;
  s.raw = lines(QString::fromUtf8(p.readAllStandardOutput()));
  for (const auto& l : s.raw) s.answers.push_back(QJsonDocument::fromJson(l.toUtf8()).object());
  s.err = QString::fromUtf8(p.readAllStandardError());
  return s;
}
}  // namespace

class TestCliServe : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void initTestCase() { QVERIFY2(QFile::exists(qEnvironmentVariable("POISE_BINARY")), "POISE_BINARY not set"); }

  void answersInOrderLikeTheCommands() {
    const QString table = "\"scene\": \"scenes/table.json\", \"object\": \"scenes/objects/cube.json\"";
    const QByteArray requests =
        ("{\"id\": 1, \"command\": \"ping\"}\n"
         "{\"id\": 2, \"command\": \"validate\", " +
         table + ", \"pose\": [1.7, 0, " + kCubeZ +
         ", 0, 0, 0, 1]}\n"
         "{\"id\": \"b\", \"command\": \"validate\", " +
         table + ", \"pose\": {\"position\": [1.9, 0, " + kCubeZ +
         "], \"quaternion\": [0, 0, 0, 1]}}\n"
         "\n"
         "{\"id\": 4, \"command\": \"robustness\", \"scene\": \"scenes/cantilever.json\", \"point\": [6.5, 0, 2.3], "
         "\"direction\": [0, 0, -1]}\n"
         "{\"id\": 5, \"command\": \"plan\", " +
         table +
         ", \"seed\": 3}\n"
         "{\"id\": 6, \"command\": \"validate\", " +
         table + ", \"pose\": [1.7, 0, " + kCubeZ + ", 0, 0, 0, 1], \"robustness_points\": 128}\n")
            .toUtf8();
    const Served s = serve(requests);
    QCOMPARE(s.code, 0);
    QCOMPARE(s.answers.size(), 6);
    QCOMPARE(s.answers[0]["id"].toInt(), 1);
    QCOMPARE(s.answers[0]["pong"].toBool(), true);
    QCOMPARE(s.answers[1]["id"].toInt(), 2);
    QCOMPARE(s.answers[1]["valid"].toBool(), true);
    QCOMPARE(s.answers[2]["id"].toString(), QString("b"));
    QCOMPARE(s.answers[2]["reasons"].toArray(), QJsonArray{"unstable: no contact forces balance cube"});
    // robustness: the value `robustness --point` prints
    const Run one = runPoise({"robustness", "scenes/cantilever.json", "--point", "6.5,0,2.3", "--direction", "0,0,-1"});
    const double expected = QJsonDocument::fromJson(one.out.toUtf8()).object()["robustness"].toDouble();
    QVERIFY2(std::abs(s.answers[3]["robustness"].toDouble() - expected) < 1e-9 * expected, qPrintable(s.raw[3]));
    QCOMPARE(s.answers[3]["body"].toString(), QString("beam"));
    // plan: the pose `plan --seed 3` writes
    QTemporaryDir dir;
    const Run plan = runPoise({"plan", "scenes/table.json", "--object", "scenes/objects/cube.json", "--seed", "3",
                               "--out", dir.filePath("p.json")});
    QCOMPARE(plan.code, 0);
    QCOMPARE(s.answers[4]["seed"].toInt(), 3);
    QCOMPARE(s.answers[4]["pose"].toObject(), QJsonDocument::fromJson(plan.out.toUtf8()).object()["pose"].toObject());
    QVERIFY(s.answers[5]["min_robustness"].toDouble() > 0);  // asked for: the robustness after placing
    QCOMPARE(s.err, QString("serve: 6 request(s) answered, 0 with an error\n"));
  }

  void badRequestsAreAnsweredAndTheServerGoesOn() {
    const QString table = "\"scene\": \"scenes/table.json\", \"object\": \"scenes/objects/cube.json\"";
    QByteArray requests;
    const QStringList bad = {
        "garbage",
        QString(200, '['),
        "[1, 2]",
        "{\"id\": 1, \"command\": \"fly\"}",
        "{\"id\": 2, \"command\": 5}",
        "{\"id\": 3}",
        "{\"id\": 4, \"command\": \"validate\", \"scene\": \"nope.json\", \"object\": \"scenes/objects/cube.json\", "
        "\"pose\": [0, 0, 3, 0, 0, 0, 1]}",
        "{\"id\": 5, \"command\": \"validate\", " + table + ", \"pose\": [0, 0, 3, 0, 0, 0, 1], \"colour\": 1}",
        "{\"id\": 6, \"command\": \"validate\", " + table + ", \"pose\": [0, 0, 3, 0, 0, 0, 0]}",
        "{\"id\": 7, \"command\": \"validate\", " + table + ", \"pose\": [0, 0, 3, \"x\", 0, 0, 1]}",
        "{\"id\": 8, \"command\": \"validate\", " + table + "}",
        "{\"id\": 9, \"command\": \"plan\", " + table + ", \"seed\": -1}",
        "{\"id\": 10, \"command\": \"robustness\", \"scene\": \"scenes/cantilever.json\", \"point\": [0, 0, 9], "
        "\"direction\": [0, 0, -1]}",
        "{\"id\": 11, \"command\": \"validate\", \"scene\": \"scenes/table.json\", \"object\": \"scenes/shelf.json\", "
        "\"pose\": [0, 0, 3, 0, 0, 0, 1]}",
        "[" + QString(2 * 1024 * 1024, ' ') + "]",
    };
    for (const auto& b : bad) requests += b.toUtf8() + "\n";
    // a scene file with a Latin-1 byte: the loader's message quotes it; the answer replaces it, the server goes on
    QTemporaryDir dir;
    QFile latin(dir.filePath("latin.json"));
    QVERIFY(latin.open(QIODevice::WriteOnly));
    latin.write("{\"format\": \"poise-scene\", \"version\": 1, \"bodies\": [{\"name\": \"caf\xe9\"");
    latin.close();
    requests += "{\"id\": 13, \"command\": \"robustness\", \"scene\": \"" + latin.fileName().toUtf8() +
                "\", \"point\": [0, 0, 1], \"direction\": [0, 0, -1]}\n";
    requests += "{\"id\": 12, \"command\": \"ping\"}";  // still answered, even without a final newline
    const Served s = serve(requests);
    QCOMPARE(s.code, 0);
    QCOMPARE(s.answers.size(), bad.size() + 2);
    const QStringList expected = {
        "not JSON; expected a JSON object, e.g. {\"command\": \"ping\"}",
        "nested deeper than 64 levels",
        "a request is a JSON object, e.g. {\"command\": \"validate\", …}",
        "command: unknown \"fly\"; expected validate, robustness, plan, sample or ping",
        "command: expected a string, got 5",
        "missing \"command\"",
        "nope.json: cannot read: No such file or directory. Check the path.",
        "unknown field \"colour\" (this command takes id, command, scene, object, pose, robustness_points, seed)",
        "the pose: the quaternion (qx, qy, qz, qw) is zero, no rotation; identity is 0,0,0,1",
        "the pose: expected finite numbers, got \"x\"",
        "missing \"pose\"",
        "seed: expected an integer from 0 to 9007199254740992, got -1",
        "point: not on the surface of any movable body (within 1e-6 m)",
        "scenes/shelf.json: is a poise-scene file, expected an object file (\"format\": \"poise-object\", e.g. "
        "scenes/objects/cube.json)",
        "request longer than 1048576 bytes",
    };
    for (int i = 0; i < expected.size(); ++i) {
      QCOMPARE(s.answers[i]["error"].toString(), expected[i]);
      QVERIFY(!s.answers[i].contains("valid"));
    }
    QCOMPARE(s.answers[3]["id"].toInt(), 1);  // the id is echoed whenever the request had one
    QVERIFY(s.answers[0]["id"].isNull());
    const QJsonObject latinAnswer = s.answers[s.answers.size() - 2];
    QCOMPARE(latinAnswer["id"].toInt(), 13);
    QVERIFY2(latinAnswer["error"].toString().startsWith(latin.fileName() + ": "), qPrintable(s.raw[s.raw.size() - 2]));
    QCOMPARE(s.answers.last()["pong"].toBool(), true);
    QCOMPARE(s.err, QString("serve: 1 request(s) answered, %1 with an error\n").arg(bad.size() + 1));
  }

  // sample needs the model support (`serve --ml`, in poise-full); its candidates are `sample`'s
  void samplesWithTheModelLikeTheCommand() {
    const QByteArray request =
        "{\"id\": 1, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"count\": 3, \"seed\": 4, "
        "\"settle\": true}\n"
        "{\"id\": 2, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"steps\": 1000}\n"
        "{\"id\": 3, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"contact_step\": 0}\n"
        "{\"id\": 4, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"preset\": \"paper\", "
        "\"guide_on\": \"sample\", \"level_step\": 0.5}\n"
        "{\"id\": 5, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"count\": 2, \"preset\": \"paper\", "
        "\"sampler\": {\"preset\": \"poise\", \"guidance\": 0.05}, \"guidance_every\": 3}\n"
        "{\"id\": 6, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"sampler_steps\": true}\n"
        "{\"id\": 7, \"command\": \"sample\", \"scene\": \"scenes/table.json\", \"object\": "
        "\"scenes/objects/cube.json\", \"model\": \"models/all.pt\", \"d_maxx\": 1}\n";
    const Served light = serve(request);
    QCOMPARE(light.answers.size(), 7);
    QCOMPARE(light.answers[0]["error"].toString(),
             QString("sample: this server has no model support; start it as `poise --no-gui serve --ml`"));
    const Served s = serve(request, {"--ml"});
    if (!POISE_HAVE_ML) {
      QCOMPARE(s.code, 2);
      QVERIFY2(s.err.startsWith("poise serve: --ml: this build has no diffusion model (it was configured with "
                                "-DPOISE_BUILD_ML=OFF)\n"),
               qPrintable(s.err));
      return;
    }
    QCOMPARE(s.code, 0);
    QCOMPARE(s.answers.size(), 7);
    QTemporaryDir dir;
    const Run one =
        runPoise({"sample", "scenes/table.json", "--object", "scenes/objects/cube.json", "--model", "models/all.pt",
                  "--count", "3", "--seed", "4", "--settle", "--out", dir.filePath("s.json")});
    QVERIFY2(one.code == 0 || one.code == 1, qPrintable(one.err));
    const QJsonObject expected = QJsonDocument::fromJson(one.out.toUtf8()).object();
    const QJsonArray got = s.answers[0]["candidates"].toArray(), want = expected["candidates"].toArray();
    QCOMPARE(got.size(), 3);
    for (int c = 0; c < 3; ++c) {
      QCOMPARE(got[c].toObject()["pose"].toObject(), want[c].toObject()["pose"].toObject());
      QCOMPARE(got[c].toObject()["valid"].toBool(), want[c].toObject()["valid"].toBool());
    }
    QCOMPARE(s.answers[0]["best"], expected["best"]);
    QCOMPARE(s.answers[0]["valid_count"], expected["valid_count"]);
    // the same settings as the command (the poise preset) and recorded the same way
    QCOMPARE(s.answers[0]["sampler"].toObject(), expected["sampler"].toObject());
    QCOMPARE(s.answers[1]["error"].toString(), QString("steps = 1000: models/all.pt was trained with 100 diffusion "
                                                       "steps; sample with at most 100"));
    QCOMPARE(s.answers[2]["error"].toString(), QString("drop_gate = 3: the drop is part of the contact step; set "
                                                       "contact_step above 0 (or drop_gate = 0)"));
    QCOMPARE(s.answers[3]["error"].toString(), QString("level_step = 0.5: the corrections move the network's clean "
                                                       "estimate; set guide_on = estimate (or level_step = 0)"));
    // the preset, then the "sampler" object, then the flat keys
    const QJsonObject five = s.answers[4]["sampler"].toObject();
    QCOMPARE(five["preset"].toString(), QString("poise"));
    QCOMPARE(five["guidance"].toDouble(), 0.05);
    QCOMPARE(five["guidance_every"].toInt(), 3);
    QCOMPARE(five["changed"].toArray(), (QJsonArray{"guidance", "guidance_every"}));
    QCOMPARE(s.answers[5]["error"].toString(),
             QString("sampler_steps: no longer a field; the poise preset (the sampler's "
                     "steps) is the default, \"preset\": \"paper\" the paper's method"));
    QCOMPARE(s.answers[6]["error"].toString(),
             QString("unknown field \"d_maxx\" (this command takes id, command, scene, "
                     "object, model, count, seed, threads, settle, robustness_points, "
                     "preset, sampler, steps, eta, guidance, guidance_every, guide_on, "
                     "guidance_iterations, d_max, robustness_cap, guidance_k, full_sum, "
                     "penetration_weight, lateral_weight, lateral_sigma, lateral_gate, "
                     "contact_step, contact_target, contact_gate, drop_gate, level_step, "
                     "level_max_deg, support_step, support_band, support_margin, "
                     "support_gate, load_step, load_margin)"));
  }

  // the example client, run as a user would: validate a plan --count output through one server
  void pythonClientValidatesAFileOfPoses() {
    QTemporaryDir dir;
    const QString plans = dir.filePath("plans.jsonl");
    const Run r = runPoise({"plan", "scenes/table.json", "--object", "scenes/objects/cube.json", "--seed", "1",
                            "--count", "5", "--out", plans});
    QCOMPARE(r.code, 0);
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.start("python3", {"scripts/poise_client.py", qEnvironmentVariable("POISE_BINARY"), "scenes/table.json",
                        "scenes/objects/cube.json", plans});
    QVERIFY(p.waitForFinished(-1));
    const QString out = QString::fromUtf8(p.readAllStandardOutput());
    QCOMPARE(p.exitCode(), 0);
    QVERIFY2(out.startsWith("5 of 5 poses valid, 0 refused; 5 requests in "), qPrintable(out));
  }
};

QTEST_GUILESS_MAIN(TestCliServe)
#include "test_cli_serve.moc"
