// The declarative option parser behind every headless command.
#include <QtTest>

#include "cli/command_line.h"

using poise::cli::CommandLine;
using poise::cli::UsageError;

namespace {
CommandLine makeCloudLike() {
  return CommandLine("cloud <scene.json> --out FILE", "Samples a cloud.",
                     {{"points", "N", "number of points", "1024"}, {"ascii", "", "text output", ""},
                      {"out", "FILE", "output file", ""}},
                     1, 1);
}

QString usageErrorOf(const std::vector<std::string>& args) {
  CommandLine cl = makeCloudLike();
  try {
    cl.parse(args);
    cl.integer("points", 1024, 1, 1000);
    cl.required("out");
  } catch (const UsageError& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}
}  // namespace

class TestCommandLine : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void parsesValuesFlagsAndPositionals() {
    CommandLine cl = makeCloudLike();
    QVERIFY(cl.parse({"scene.json", "--points", "64", "--ascii", "--out=x.ply"}));
    QCOMPARE(cl.positional(), std::vector<std::string>{"scene.json"});
    QCOMPARE(cl.integer("points", 1024, 1, 1000), 64LL);
    QVERIFY(cl.flag("ascii"));
    QCOMPARE(cl.required("out"), std::string("x.ply"));
    QCOMPARE(cl.valueOr("missing", "fallback"), std::string("fallback"));
  }

  void helpComesFromTheDeclaration() {
    CommandLine cl = makeCloudLike();
    QVERIFY(!cl.parse({"--help"}));
    QCOMPARE(QString::fromStdString(cl.help()),
             QString("usage: poise --no-gui cloud <scene.json> --out FILE\n\nSamples a cloud.\n\noptions:\n"
                     "  --points N              number of points (default: 1024)\n"
                     "  --ascii                 text output\n"
                     "  --out FILE              output file\n"
                     "  --help                  show this help\n"));
  }

  void usageErrorsNameTheProblem_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    QTest::newRow("unknown option") << QStringList{"s.json", "--pionts", "5"}
                                    << "unknown option --pionts\nusage: poise --no-gui cloud <scene.json> --out FILE (see --help)";
    QTest::newRow("missing value") << QStringList{"s.json", "--points"} << "option --points needs a value N";
    QTest::newRow("not an integer") << QStringList{"s.json", "--points", "ten", "--out", "x"}
                                    << "--points: expected an integer, got \"ten\"";
    QTest::newRow("out of range") << QStringList{"s.json", "--points", "0", "--out", "x"}
                                  << "--points: must be in [1, 1000], got 0";
    QTest::newRow("missing required") << QStringList{"s.json"}
                                      << "missing --out FILE\nusage: poise --no-gui cloud <scene.json> --out FILE (see --help)";
    QTest::newRow("too many") << QStringList{"a.json", "b.json"}
                              << "wrong number of arguments (2)\nusage: poise --no-gui cloud <scene.json> --out FILE (see --help)";
    QTest::newRow("flag with value") << QStringList{"s.json", "--ascii=yes"} << "option --ascii takes no value";
  }
  void usageErrorsNameTheProblem() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    std::vector<std::string> a;
    for (const auto& s : args) a.push_back(s.toStdString());
    QCOMPARE(usageErrorOf(a), message);
  }
};

QTEST_GUILESS_MAIN(TestCommandLine)
#include "test_command_line.moc"
