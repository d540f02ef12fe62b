#include "recent_files.h"

#include <QAction>
#include <QDir>
#include <QFileInfo>
#include <QMenu>
#include <QSettings>

namespace poise::gui {

namespace {

QString normalised(const QString& path) { return QDir::cleanPath(QFileInfo(path).absoluteFilePath()); }

}  // namespace

RecentFiles::RecentFiles(QObject* parent, QString settingsKey) : QObject(parent), key_(std::move(settingsKey)) {}

QStringList RecentFiles::files() const {
  QStringList result;
  for (const QString& path : QSettings().value(key_).toStringList()) {
    const QString p = normalised(path);
    if (!path.isEmpty() && !result.contains(p)) result.append(p);
    if (result.size() == kMaximum) break;
  }
  return result;
}

void RecentFiles::add(const QString& path) {
  if (path.isEmpty()) return;
  const QString p = normalised(path);
  QStringList list = files();
  list.removeAll(p);
  list.prepend(p);
  while (list.size() > kMaximum) list.removeLast();
  store(list);
}

void RecentFiles::remove(const QString& path) {
  QStringList list = files();
  if (list.removeAll(normalised(path)) > 0) store(list);
}

void RecentFiles::clear() { store({}); }

void RecentFiles::store(const QStringList& list) {
  QSettings().setValue(key_, list);
  Q_EMIT changed();
}

void RecentFiles::populate(QMenu* menu) {
  menu->clear();
  const QStringList list = files();
  for (int i = 0; i < list.size(); ++i) {
    const QString path = list[i];
    QAction* action = menu->addAction(QStringLiteral("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()));
    action->setObjectName(QStringLiteral("actionRecentFile%1").arg(i + 1));
    action->setToolTip(path);
    action->setStatusTip(path);
    connect(action, &QAction::triggered, this, [this, path] { Q_EMIT fileRequested(path); });
  }
  if (list.isEmpty()) menu->addAction(tr("No Recent Files"))->setEnabled(false);
  menu->addSeparator();
  QAction* clearAction = menu->addAction(tr("Clear Recent Files"));
  clearAction->setObjectName(QStringLiteral("actionClearRecentFiles"));
  clearAction->setEnabled(!list.isEmpty());
  connect(clearAction, &QAction::triggered, this, &RecentFiles::clear);
}

}  // namespace poise::gui
