// The declarative option parser behind every headless command.
#include <QtTest>

#include "cli/command_line.h"

using poise::cli::CommandLine;
using poise::cli::UsageError;

namespace {
CommandLine makeCloudLike() {
  return CommandLine("cloud <scene.json> --out FILE", "Samples a cloud.",
                     {{"points", "N", "number of points", "1024"},
                      {"ascii", "", "text output", ""},
                      {"out", "FILE", "output file", ""}},
                     1, 1);
}

struct Kernel {  // an option struct as the library declares them: the defaults live here only
  double width = 0.05;
  int neighbours = 16;
  bool everyPair = false;
};

const poise::cli::OptionTable<Kernel>& kernelTable() {
  static const auto table = poise::cli::OptionTable<Kernel>()
                                .real("width", "M", "kernel width (m)", &Kernel::width, 1e-6, 1e3)
                                .integer("neighbours", "K", "neighbours per point", &Kernel::neighbours, 1, 100)
                                .flag("every-pair", "sum over every pair", &Kernel::everyPair);
  return table;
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

  // one declaration gives the --help rows (defaults from the struct) and the parse into the struct
  void optionTablesAreDeclaredOnce() {
    const auto rows = kernelTable().rows();
    QCOMPARE(int(rows.size()), 3);
    QCOMPARE(rows[0].defaultValue, std::string("0.05"));
    QCOMPARE(rows[1].defaultValue, std::string("16"));
    QCOMPARE(rows[2].defaultValue, std::string(""));
    QCOMPARE(rows[2].valueName, std::string(""));
    CommandLine cl("k", "kernel", rows, 0, 0);
    QVERIFY(cl.parse({"--neighbours", "4", "--every-pair"}));
    const Kernel k = kernelTable().parse(cl);
    QCOMPARE(k.width, 0.05);  // absent: the struct's default
    QCOMPARE(k.neighbours, 4);
    QVERIFY(k.everyPair);
    QVERIFY2(cl.help().find("--width M") != std::string::npos && cl.help().find("(default: 0.05)") != std::string::npos,
             cl.help().c_str());
    CommandLine bad("k", "kernel", rows, 0, 0);
    QVERIFY(bad.parse({"--width", "0"}));
    try {
      kernelTable().parse(bad);
      QFAIL("a width out of range parsed");
    } catch (const UsageError& e) {
      QCOMPARE(std::string(e.what()), std::string("--width: expected a number in [1e-06, 1000], got 0"));
    }
  }

  void usageErrorsNameTheProblem_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    QTest::newRow("unknown option")
        << QStringList{"s.json", "--pionts", "5"}
        << "unknown option --pionts\nusage: poise --no-gui cloud <scene.json> --out FILE (see --help)";
    QTest::newRow("missing value") << QStringList{"s.json", "--points"} << "option --points needs a value N";
    QTest::newRow("not an integer") << QStringList{"s.json", "--points", "ten", "--out", "x"}
                                    << "--points: expected an integer, got \"ten\"";
    QTest::newRow("out of range") << QStringList{"s.json", "--points", "0", "--out", "x"}
                                  << "--points: must be in [1, 1000], got 0";
    QTest::newRow("missing required")
        << QStringList{"s.json"}
        << "missing --out FILE\nusage: poise --no-gui cloud <scene.json> --out FILE (see --help)";
    QTest::newRow("too many")
        << QStringList{"a.json", "b.json"}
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
