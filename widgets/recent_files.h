#pragma once
// RecentFiles: the most recently opened or saved scene files, newest first, kept in QSettings.
#include <QObject>
#include <QStringList>

class QMenu;

namespace poise::gui {

class RecentFiles : public QObject {
  Q_OBJECT

 public:
  static constexpr int kMaximum = 8;

  /// `settingsKey` is the QSettings key holding the list (the application's default settings).
  explicit RecentFiles(QObject* parent = nullptr, QString settingsKey = QStringLiteral("recentFiles"));

  /// Newest first, absolute paths, at most kMaximum, no duplicates.
  QStringList files() const;
  /// Put `path` first (made absolute; an older entry of it is dropped).
  void add(const QString& path);
  void remove(const QString& path);
  void clear();

  /// Fill `menu` with one action per file (objectName "actionRecentFile<N>") and "Clear Recent Files";
  /// call again whenever the list changes (MainWindow does so on aboutToShow).
  void populate(QMenu* menu);

 Q_SIGNALS:
  void fileRequested(const QString& path);
  void changed();

 private:
  void store(const QStringList& files);
  QString key_;
};

}  // namespace poise::gui
