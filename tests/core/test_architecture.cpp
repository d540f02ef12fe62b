// Layering rules: core/ includes no Qt or VTK header, torch only inside core/ml/, and MuJoCo's headers only
// in core/sim/src/simulate.cpp (everything else sees Poise's types).
#include <QDirIterator>
#include <QRegularExpression>
#include <QtTest>

// an #include of a Qt header (QString, QtCore/...) or a VTK header (vtkActor.h, QVTK...)
static const QRegularExpression& qtOrVtkInclude() {
  static const QRegularExpression re(
      "^\\s*#\\s*include\\s*[<\"]\\s*(Q[A-Za-z0-9_]*(\\.h)?|Qt[A-Za-z0-9_]*/[^>\"]*|vtk[A-Za-z0-9_]*\\.h|QVTK[^>\"]*)"
      "\\s*[>\"]");
  return re;
}

class TestArchitecture : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void coreHasNoQtVtkOrTorch() {
    const QString core = QStringLiteral(POISE_SOURCE_DIR "/core");
    QVERIFY(QDir(core).exists());
    const QRegularExpression& qtOrVtk = qtOrVtkInclude();
    const QRegularExpression torch("^\\s*#\\s*include\\s*[<\"]\\s*(torch|ATen|c10|caffe2)/");
    const QRegularExpression mujoco("^\\s*#\\s*include\\s*[<\"]\\s*mujoco/");
    QStringList offenders;
    int files = 0;
    QDirIterator it(core, {"*.h", "*.hpp", "*.cpp", "*.cc", "*.cxx", "*.inl"}, QDir::Files,
                    QDirIterator::Subdirectories);
    while (it.hasNext()) {
      const QString path = it.next();
      ++files;
      const bool inMl = path.contains("/core/ml/");
      const bool mayUseMujoco = path.endsWith("/core/sim/src/simulate.cpp");
      QFile f(path);
      QVERIFY(f.open(QIODevice::ReadOnly));
      int line = 0;
      for (const QByteArray& raw : f.readAll().split('\n')) {
        ++line;
        const QString text = QString::fromUtf8(raw);
        if (qtOrVtk.match(text).hasMatch() || (!inMl && torch.match(text).hasMatch()) ||
            (!mayUseMujoco && mujoco.match(text).hasMatch())) {
          offenders << QString("%1:%2: %3").arg(path).arg(line).arg(text.trimmed());
        }
      }
    }
    QVERIFY2(files > 10, "expected the core sources to be scanned");
    QVERIFY2(offenders.isEmpty(), qPrintable("forbidden includes in core/:\n" + offenders.join('\n')));
  }

  void patternsCatchWhatTheyShould() {
    // the rule itself must be able to fail
    const QRegularExpression& qtOrVtk = qtOrVtkInclude();
    QVERIFY(qtOrVtk.match("#include <QString>").hasMatch());
    QVERIFY(qtOrVtk.match("#include <QtCore/QObject>").hasMatch());
    QVERIFY(qtOrVtk.match("  #  include \"vtkActor.h\"").hasMatch());
    QVERIFY(!qtOrVtk.match("#include <Eigen/Core>").hasMatch());
    QVERIFY(!qtOrVtk.match("#include \"poise/geometry.h\"").hasMatch());
  }
};

QTEST_GUILESS_MAIN(TestArchitecture)
#include "test_architecture.moc"
