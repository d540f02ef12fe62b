#pragma once
// Runs the real poise binary (POISE_BINARY, set by CTest) headless and captures what it prints.
#include <QFile>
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

inline QStringList lines(const QString& s) { return s.split('\n', Qt::SkipEmptyParts); }

inline QByteArray fileBytes(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}


}  // namespace poise::test
