#pragma once
// Runs the real poise binary (POISE_BINARY, set by CTest) headless and captures what it prints.
#include <linux/capability.h>
#include <sys/prctl.h>
#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMap>
#include <QProcess>
#include <QString>
#include <QStringList>

namespace poise::test {

struct Run {
  int code = -1;
  QString out, err;
};

inline Run runPoise(const QStringList& args, const QString& workDir = QString(POISE_SOURCE_DIR)) {
  QProcess p;
  p.setWorkingDirectory(workDir);
  p.start(qEnvironmentVariable("POISE_BINARY"), QStringList{"--no-gui"} + args);
  // no wall-clock limit here: CTest gives every suite its declared budget
  if (!p.waitForFinished(-1)) return {};
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, QString::fromUtf8(p.readAllStandardOutput()),
          QString::fromUtf8(p.readAllStandardError())};
}

/// For a child process run as root: gives up the capabilities that bypass file permissions (CAP_DAC_OVERRIDE,
/// CAP_DAC_READ_SEARCH) from its bounding set, so that a folder's mode applies to it as to anyone
inline void dropFilePermissionCapabilities() {
  ::prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0);
  ::prctl(PR_CAPBSET_DROP, CAP_DAC_READ_SEARCH, 0, 0, 0);
}

inline QStringList lines(const QString& s) { return s.split('\n', Qt::SkipEmptyParts); }

inline QByteArray fileBytes(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// every file of a dataset folder (relative path → bytes) except the manifest's timing section and the
/// units' timing sidecars: what must be byte-identical between two runs of the same seed
inline QMap<QString, QByteArray> datasetContents(const QString& dir) {
  QMap<QString, QByteArray> out;
  QDirIterator it(dir, QDir::Files, QDirIterator::Subdirectories);
  while (it.hasNext()) {
    const QString path = it.next();
    const QString rel = QDir(dir).relativeFilePath(path);
    if (rel.endsWith(".timing.json")) continue;
    QByteArray bytes = fileBytes(path);
    if (rel == "manifest.json") {
      QJsonObject m = QJsonDocument::fromJson(bytes).object();
      if (!m.contains("timing")) qFatal("%s/manifest.json has no timing section", qPrintable(dir));
      m.remove("timing");
      bytes = QJsonDocument(m).toJson();
    }
    out[rel] = bytes;
  }
  return out;
}

}  // namespace poise::test
