// SceneDocument: load, dirty flag, save round trip, and a bad file leaving the current scene untouched.
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "test_support.h"

using poise::app::SceneDocument;

namespace {

QString tablePath() { return QString::fromStdString(poise::test::sourcePath("scenes/table.json")); }

std::string readText(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return f.readAll().toStdString();
}

}  // namespace

class TestSceneDocument : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void newDocumentIsEmptyAndClean() {
    SceneDocument doc;
    QVERIFY(doc.scene().bodies.empty());
    QVERIFY(doc.filePath().isEmpty());
    QCOMPARE(doc.displayName(), QStringLiteral("untitled"));
    QVERIFY(!doc.isDirty());
  }

  void loadsBenchmarkScene() {
    SceneDocument doc;
    QSignalSpy changed(&doc, &SceneDocument::changed);
    QSignalSpy fileChanged(&doc, &SceneDocument::fileChanged);
    QSignalSpy dirtyChanged(&doc, &SceneDocument::dirtyChanged);
    poise::Diagnostics diagnostics;
    QVERIFY2(doc.load(tablePath(), &diagnostics), diagnostics.format().c_str());
    QVERIFY(!diagnostics.hasErrors());

    const auto& bodies = doc.scene().bodies;
    QCOMPARE(bodies.size(), std::size_t(4));
    QCOMPARE(QString::fromStdString(bodies[0].name), QStringLiteral("ground"));
    QVERIFY(bodies[0].fixed);
    QCOMPARE(QString::fromStdString(bodies[3].name), QStringLiteral("top"));
    QCOMPARE(doc.filePath(), QFileInfo(tablePath()).absoluteFilePath());
    QCOMPARE(doc.displayName(), QStringLiteral("table.json"));
    QVERIFY(!doc.isDirty());
    QCOMPARE(changed.count(), 1);
    QCOMPARE(fileChanged.count(), 1);
    QCOMPARE(dirtyChanged.count(), 0);
  }

  void editMakesDirtyAndSaveCleans() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    SceneDocument doc;
    QVERIFY(doc.load(tablePath()));
    QSignalSpy dirtyChanged(&doc, &SceneDocument::dirtyChanged);

    poise::SceneSpec edited = doc.scene();
    edited.bodies[3].mass = 2.5;
    doc.setScene(edited);
    QVERIFY(doc.isDirty());
    QCOMPARE(dirtyChanged.count(), 1);
    QCOMPARE(dirtyChanged.takeFirst().at(0).toBool(), true);
    QCOMPARE(doc.filePath(), QFileInfo(tablePath()).absoluteFilePath());  // an edit keeps the file

    const QString copy = dir.filePath("table-edited.json");
    QString error;
    QVERIFY2(doc.saveAs(copy, &error), qPrintable(error));
    QVERIFY(!doc.isDirty());
    QCOMPARE(dirtyChanged.count(), 1);
    QCOMPARE(dirtyChanged.takeFirst().at(0).toBool(), false);
    QCOMPARE(doc.filePath(), QFileInfo(copy).absoluteFilePath());
    QCOMPARE(doc.displayName(), QStringLiteral("table-edited.json"));
  }

  void saveRoundTripsTheScene() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    SceneDocument doc;
    QVERIFY(doc.load(tablePath()));
    const QString copy = dir.filePath("copy.json");
    QVERIFY(doc.saveAs(copy));
    QVERIFY(QFileInfo::exists(copy));

    SceneDocument reread;
    poise::Diagnostics diagnostics;
    QVERIFY2(reread.load(copy, &diagnostics), diagnostics.format().c_str());
    QVERIFY(reread.scene() == doc.scene());
    QCOMPARE(reread.scene().bodies[1].X_WB.position.x(), -0.6);
    QCOMPARE(*reread.scene().bodies[1].mass, 1.0);

    // Save writes to the document's own file again; no temporary file is left behind
    QVERIFY(doc.save());
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{QStringLiteral("copy.json")});
  }

  void saveWithoutFileFails() {
    SceneDocument doc;
    QString error;
    QVERIFY(!doc.save(&error));
    QVERIFY(error.contains("Save As"));
  }

  void saveToUnwritablePathKeepsState() {
    SceneDocument doc;
    QVERIFY(doc.load(tablePath()));
    poise::SceneSpec edited = doc.scene();
    edited.name = "edited";
    doc.setScene(edited);
    QString error;
    QVERIFY(!doc.saveAs("/nonexistent-folder-for-poise-tests/out.json", &error));
    QVERIFY(!error.isEmpty());
    QVERIFY(doc.isDirty());
    QCOMPARE(doc.filePath(), QFileInfo(tablePath()).absoluteFilePath());
  }

  void malformedFileLeavesSceneUntouched_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("expected");  // regular expression on the formatted diagnostics
    std::string negativeMass = readText(tablePath());
    const auto at = negativeMass.find("\"mass\": 1");
    QVERIFY(at != std::string::npos);
    negativeMass.replace(at, 9, "\"mass\": -1");
    QTest::newRow("negative mass") << QString::fromStdString(negativeMass)
                                   << QStringLiteral("bad\\.json: /bodies/1/mass: .*-1");
    QTest::newRow("truncated JSON") << QStringLiteral("{\"format\": \"poise-scene\", \"version\": 1, \"bodies\": [")
                                    << QStringLiteral("bad\\.json");
    QTest::newRow("not a scene") << QStringLiteral("{\"format\": \"something-else\"}") << QStringLiteral("bad\\.json");
  }

  void malformedFileLeavesSceneUntouched() {
    QFETCH(QString, text);
    QFETCH(QString, expected);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString bad = QString::fromStdString(poise::test::writeText(dir, "bad.json", text.toStdString()));

    SceneDocument doc;
    QVERIFY(doc.load(tablePath()));
    poise::SceneSpec edited = doc.scene();
    edited.bodies[2].name = "renamed";
    doc.setScene(edited);  // dirty, unsaved work that must survive the failed load
    const poise::SceneSpec before = doc.scene();

    QSignalSpy changed(&doc, &SceneDocument::changed);
    QSignalSpy aboutToChange(&doc, &SceneDocument::aboutToChange);
    QSignalSpy fileChanged(&doc, &SceneDocument::fileChanged);
    poise::Diagnostics diagnostics;
    QVERIFY(!doc.load(bad, &diagnostics));
    QVERIFY(diagnostics.hasErrors());
    const QString formatted = QString::fromStdString(diagnostics.format());
    QVERIFY2(QRegularExpression(expected).match(formatted).hasMatch(), qPrintable(formatted));

    QVERIFY(doc.scene() == before);
    QCOMPARE(QString::fromStdString(doc.scene().bodies[2].name), QStringLiteral("renamed"));
    QVERIFY(doc.isDirty());
    QCOMPARE(doc.filePath(), QFileInfo(tablePath()).absoluteFilePath());
    QCOMPARE(changed.count(), 0);
    QCOMPARE(aboutToChange.count(), 0);
    QCOMPARE(fileChanged.count(), 0);
  }

  void missingFileReportsAnError() {
    SceneDocument doc;
    poise::Diagnostics diagnostics;
    QVERIFY(!doc.load("/nonexistent-folder-for-poise-tests/none.json", &diagnostics));
    QVERIFY(diagnostics.hasErrors());
    QVERIFY(doc.scene().bodies.empty());
    QVERIFY(doc.filePath().isEmpty());
  }

  void clearGivesUntitledCleanScene() {
    SceneDocument doc;
    QVERIFY(doc.load(tablePath()));
    QSignalSpy changed(&doc, &SceneDocument::changed);
    doc.clear();
    QVERIFY(doc.scene().bodies.empty());
    QVERIFY(doc.filePath().isEmpty());
    QVERIFY(!doc.isDirty());
    QCOMPARE(changed.count(), 1);
  }
};

QTEST_GUILESS_MAIN(TestSceneDocument)
#include "test_scene_document.moc"
