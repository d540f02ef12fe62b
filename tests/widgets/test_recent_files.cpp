// RecentFiles: newest first, absolute, no duplicates, at most kMaximum, kept in QSettings; the menu it fills;
// with no document and no recent file, File > Open starts in the shipped scenes.
#include <QAction>
#include <QApplication>
#include <QFileDialog>
#include <QMenu>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTimer>
#include <QtTest>

#include "file_actions.h"
#include "recent_files.h"
#include "scene_document.h"

using poise::gui::RecentFiles;

class TestRecentFiles : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QCoreApplication::setOrganizationName(QStringLiteral("PoiseTest"));
    QCoreApplication::setApplicationName(QStringLiteral("test_recent_files"));
  }
  void init() { RecentFiles().clear(); }

  void newestFirstWithoutDuplicates() {
    RecentFiles recent;
    QSignalSpy changed(&recent, &RecentFiles::changed);
    recent.add("/tmp/a.json");
    recent.add("/tmp/b.json");
    recent.add("/tmp/./a.json");  // same file again: moves to the front
    QCOMPARE(recent.files(), (QStringList{"/tmp/a.json", "/tmp/b.json"}));
    QCOMPARE(changed.count(), 3);
    recent.remove("/tmp/a.json");
    QCOMPARE(recent.files(), QStringList{"/tmp/b.json"});
  }

  void relativePathsBecomeAbsolute() {
    RecentFiles recent;
    recent.add("scene.json");
    QCOMPARE(recent.files(), QStringList{QDir::current().absoluteFilePath("scene.json")});
  }

  void keepsAtMostTheMaximum() {
    RecentFiles recent;
    for (int i = 0; i < RecentFiles::kMaximum + 3; ++i) recent.add(QStringLiteral("/tmp/s%1.json").arg(i));
    const QStringList files = recent.files();
    QCOMPARE(files.size(), RecentFiles::kMaximum);
    QCOMPARE(files.first(), QStringLiteral("/tmp/s%1.json").arg(RecentFiles::kMaximum + 2));
  }

  void persistsInSettings() {
    RecentFiles(nullptr, QStringLiteral("recentFiles")).add("/tmp/kept.json");
    QCOMPARE(RecentFiles().files(), QStringList{"/tmp/kept.json"});
  }

  void openStartsInTheShippedScenesFirst() {
    qunsetenv("POISE_DATA_DIR");
    RecentFiles recent;
    poise::app::SceneDocument document;
    QWidget window;
    poise::gui::FileActions actions(&document, &recent, &window);
    // the folder the Open dialog shows, read once it is up; then it is closed
    const auto openedFolder = [&] {
      QString shown;
      QTimer::singleShot(0, [&shown] {
        if (auto* dialog = qobject_cast<QFileDialog*>(QApplication::activeModalWidget())) {
          shown = dialog->directory().absolutePath();
          dialog->reject();
        }
      });
      actions.openAction()->trigger();
      return shown;
    };
    QCOMPARE(openedFolder(), QDir(QStringLiteral(POISE_SOURCE_DIR "/scenes")).absolutePath());
    // once a file was opened, its folder instead
    recent.add(QStringLiteral(POISE_SOURCE_DIR "/scenes/objects/cube.json"));
    QCOMPARE(openedFolder(), QDir(QStringLiteral(POISE_SOURCE_DIR "/scenes/objects")).absolutePath());
  }

  void menuOpensTheChosenFile() {
    RecentFiles recent;
    recent.add("/tmp/one.json");
    recent.add("/tmp/two.json");
    QMenu menu;
    recent.populate(&menu);
    auto* first = menu.findChild<QAction*>("actionRecentFile1");
    QVERIFY(first);
    QVERIFY(first->text().contains("two.json"));
    QSignalSpy requested(&recent, &RecentFiles::fileRequested);
    first->trigger();
    QCOMPARE(requested.count(), 1);
    QCOMPARE(requested.at(0).at(0).toString(), QStringLiteral("/tmp/two.json"));

    menu.findChild<QAction*>("actionClearRecentFiles")->trigger();
    QVERIFY(recent.files().isEmpty());
    recent.populate(&menu);
    QVERIFY(!menu.findChild<QAction*>("actionRecentFile1"));
  }
};

QTEST_MAIN(TestRecentFiles)
#include "test_recent_files.moc"
