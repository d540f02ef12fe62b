// Scaling out, on the real binary: two training processes on the loopback interface (c10d, Gloo) train the
// same model as one, a distributed run resumes, a process that is missing or dies makes the others fail
// with a message (never hang); the Slurm and Kubernetes job arrays of packaging/cluster pass their linters
// and, run as local processes, make the dataset of one process.
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <QDirIterator>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>

#include "cli/cli_runner.h"

using namespace poise::test;

namespace {

const QStringList kTrain = {"--epochs", "3", "--batch", "8", "--network-points", "64", "--seed", "2"};

// a TCP port nobody listens on now (the kernel's choice for port 0)
int freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    qFatal("no free port");
  }
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

// one process of a run of `size`, started (not waited for)
std::unique_ptr<QProcess> startRank(int rank, int size, int port, const QStringList& args) {
  auto p = std::make_unique<QProcess>();
  p->setWorkingDirectory(QStringLiteral(POISE_SOURCE_DIR));
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("WORLD_SIZE", QString::number(size));
  env.insert("RANK", QString::number(rank));
  env.insert("MASTER_ADDR", "127.0.0.1");
  env.insert("MASTER_PORT", QString::number(port));
  p->setProcessEnvironment(env);
  p->start(qEnvironmentVariable("POISE_BINARY"), QStringList{"--no-gui", "train", "--distributed"} + args);
  return p;
}

Run finish(QProcess& p) {
  p.waitForFinished(-1);  // the run's own --distributed-timeout bounds it; CTest's budget bounds the suite
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, QString::fromUtf8(p.readAllStandardOutput()),
          QString::fromUtf8(p.readAllStandardError())};
}

// the loss column of a training log
QVector<double> losses(const QString& logFile) {
  QVector<double> out;
  const QStringList rows = lines(QString::fromUtf8(fileBytes(logFile)));
  for (int i = 1; i < rows.size(); ++i) out.push_back(rows[i].split(',')[1].toDouble());
  return out;
}

Run runProgram(const QString& program, const QStringList& args, const QProcessEnvironment& env) {
  QProcess p;
  p.setWorkingDirectory(QStringLiteral(POISE_SOURCE_DIR));
  p.setProcessEnvironment(env);
  p.start(program, args);
  return finish(p);
}

const QString kCluster = QStringLiteral(POISE_SOURCE_DIR "/packaging/cluster/");
const QString kSmallDataset =
    "--scenes table,cantilever --per-scene 12 --unit-size 4 --seed 3 --scene-points 256 "
    "--object-points 256";

}  // namespace

class TestCliDistributed : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString data_;

  QString path(const QString& name) const { return dir_.filePath(name); }

  void compareLosses(const QVector<double>& a, const QVector<double>& b) {
    QCOMPARE(a.size(), b.size());
    for (int i = 0; i < a.size(); ++i) {
      QVERIFY2(std::abs(a[i] - b[i]) <= 1e-4 * std::abs(a[i]),
               qPrintable(QString("epoch %1: %2 vs %3").arg(i).arg(a[i], 0, 'g', 10).arg(b[i], 0, 'g', 10)));
    }
  }

 private Q_SLOTS:
  void initTestCase() {
    data_ = path("data");
    const Run r = runPoise({"dataset", "--scenes", "table,cantilever", "--per-scene", "8", "--unit-size", "8",
                            "--scene-points", "256", "--object-points", "256", "--out", data_});
    QVERIFY2(r.code == 0, qPrintable(r.err));
  }

  // the same global batch and seed: two processes give one process's loss curve, and only rank 0 writes
  void twoProcessesTrainAsOne() {
    const Run one = runPoise(QStringList{"train", "--data", data_, "--out", path("one.pt")} + kTrain);
    QVERIFY2(one.code == 0, qPrintable(one.err));
    const int port = freePort();
    const QStringList args = QStringList{"--data", data_, "--out", path("two.pt")} + kTrain;
    auto r0 = startRank(0, 2, port, args);
    auto r1 = startRank(1, 2, port, args);
    const Run a = finish(*r0), b = finish(*r1);
    QVERIFY2(a.code == 0, qPrintable(a.err));
    QVERIFY2(b.code == 0, qPrintable(b.err));
    QVERIFY2(a.err.contains("train: rank 0 of 2 at 127.0.0.1:" + QString::number(port) + "\n"), qPrintable(a.err));
    QVERIFY2(b.err.contains("train: rank 1 of 2 at 127.0.0.1:" + QString::number(port) + "\n"), qPrintable(b.err));
    QVERIFY2(b.err.contains("; rank 0 writes the model\n"), qPrintable(b.err));
    QVERIFY2(!b.err.contains("train: 16 placements"), qPrintable(b.err));  // the banner is rank 0's
    compareLosses(losses(path("one.pt.log.csv")), losses(path("two.pt.log.csv")));
    // the models sample the same candidates, to float rounding
    const QStringList sample = {"sample",         "table", "--count",         "3",   "--steps",    "10",
                                "--scene-points", "256",   "--object-points", "256", "--guidance", "0"};
    const Run s1 = runPoise(sample + QStringList{"--model", path("one.pt"), "--out", path("s1.json")});
    const Run s2 = runPoise(sample + QStringList{"--model", path("two.pt"), "--out", path("s2.json")});
    QVERIFY(s1.code == 0 || s1.code == 1);
    QVERIFY(s2.code == 0 || s2.code == 1);
    const auto c1 = QJsonDocument::fromJson(s1.out.toUtf8()).object()["candidates"].toArray();
    const auto c2 = QJsonDocument::fromJson(s2.out.toUtf8()).object()["candidates"].toArray();
    QCOMPARE(c1.size(), 3);
    QCOMPARE(c2.size(), 3);
    for (int k = 0; k < 3; ++k) {
      const auto p1 = c1[k].toObject()["pose"].toObject()["position"].toArray();
      const auto p2 = c2[k].toObject()["pose"].toObject()["position"].toArray();
      for (int j = 0; j < 3; ++j) QVERIFY(std::abs(p1[j].toDouble() - p2[j].toDouble()) < 1e-3);
    }
  }

  // a distributed run stopped by Ctrl-C (to rank 0 alone: every rank stops after the same epoch) and
  // resumed gives the uninterrupted curve
  void aDistributedRunResumes() {
    const QStringList options = {"--epochs", "12", "--batch", "8", "--network-points", "64", "--seed", "2"};
    const Run one = runPoise(QStringList{"train", "--data", data_, "--out", path("ref12.pt")} + options);
    QVERIFY2(one.code == 0, qPrintable(one.err));
    const QStringList args =
        QStringList{"--data", data_, "--out", path("part.pt"), "--checkpoint", path("run.ckpt")} + options;
    {
      const int port = freePort();
      auto r0 = startRank(0, 2, port, args);
      auto r1 = startRank(1, 2, port, args);
      QVERIFY(r0->waitForStarted(-1) && r1->waitForStarted(-1));
      while (losses(path("part.pt.log.csv")).isEmpty() && r0->state() == QProcess::Running) QThread::msleep(20);
      ::kill(static_cast<pid_t>(r0->processId()), SIGINT);
      const Run a = finish(*r0), b = finish(*r1);
      QVERIFY2(a.code == 1, qPrintable(a.err));
      QVERIFY2(a.err.contains("; continue with --resume " + path("run.ckpt")), qPrintable(a.err));
      QVERIFY2(b.code == 1, qPrintable(b.err));
    }
    const int stoppedAfter = losses(path("part.pt.log.csv")).size();
    QVERIFY(stoppedAfter >= 1 && stoppedAfter < 12);
    const int port = freePort();
    auto r0 = startRank(0, 2, port, args + QStringList{"--resume", path("run.ckpt")});
    auto r1 = startRank(1, 2, port, args + QStringList{"--resume", path("run.ckpt")});
    const Run a = finish(*r0), b = finish(*r1);
    QVERIFY2(a.code == 0, qPrintable(a.err));
    QVERIFY2(b.code == 0, qPrintable(b.err));
    QVERIFY2(a.err.contains("resuming after epoch " + QString::number(stoppedAfter)), qPrintable(a.err));
    compareLosses(losses(path("ref12.pt.log.csv")), losses(path("part.pt.log.csv")));
  }

  // ranks started with different options would run different collectives: each says what differs
  void ranksThatDisagreeSaySo() {
    const int port = freePort();
    const QStringList args = {"--data",
                              data_,
                              "--out",
                              path("disagree.pt"),
                              "--batch",
                              "8",
                              "--network-points",
                              "64",
                              "--distributed-timeout",
                              "60"};
    auto r0 = startRank(0, 2, port, args + QStringList{"--epochs", "3"});
    auto r1 = startRank(1, 2, port, args + QStringList{"--epochs", "4"});
    const Run a = finish(*r0), b = finish(*r1);
    QCOMPARE(a.code, 1);
    QCOMPARE(b.code, 1);
    QVERIFY2(a.err.contains("distributed training: the processes disagree on the epochs (rank 0 has 3); start every "
                            "rank with the same data, options and checkpoint"),
             qPrintable(a.err));
    QVERIFY2(b.err.contains("the processes disagree on the epochs (rank 1 has 4)"), qPrintable(b.err));
    QVERIFY(!QFile::exists(path("disagree.pt")));
  }

  // a rank that never comes: the other fails after the timeout, naming the address; nothing is written
  void aMissingProcessFailsTheRun() {
    const int port = freePort();
    auto r0 = startRank(0, 2, port,
                        QStringList{"--data", data_, "--out", path("alone.pt"), "--distributed-timeout", "3"} + kTrain);
    const Run a = finish(*r0);
    QCOMPARE(a.code, 1);
    QVERIFY2(a.err.contains("distributed training: rank 0 could not meet the 2 processes of the run at 127.0.0.1:" +
                            QString::number(port) + " within 3 s"),
             qPrintable(a.err));
    QVERIFY(!QFile::exists(path("alone.pt")));
  }

  // a rank killed in the middle of the run: the survivor stops with a message instead of waiting forever
  void aProcessThatDiesFailsTheOthers() {
    const int port = freePort();
    const QStringList args = {
        "--data", data_,    "--out", path("killed.pt"),       "--epochs", "400", "--batch", "8", "--network-points",
        "64",     "--seed", "2",     "--distributed-timeout", "60"};
    auto r0 = startRank(0, 2, port, args);
    auto r1 = startRank(1, 2, port, args);
    QVERIFY(r0->waitForStarted(-1) && r1->waitForStarted(-1));
    // once an epoch is logged both ranks are in the run
    while (losses(path("killed.pt.log.csv")).isEmpty() && r0->state() == QProcess::Running) QThread::msleep(50);
    r1->kill();
    const Run b = finish(*r1);
    const Run a = finish(*r0);
    QCOMPARE(a.code, 1);
    QVERIFY2(a.err.contains("distributed training: rank 0 of 2 lost the other processes"), qPrintable(a.err + b.err));
    QVERIFY(!QFile::exists(path("killed.pt")));
  }

  // the job scripts pass the linters Debian has for them
  void clusterFilesPassTheirLinters() {
    const QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    const Run sc = runProgram("shellcheck",
                              {"-s", "bash", kCluster + "dataset-array.sbatch", kCluster + "dataset-merge.sbatch",
                               kCluster + "train-distributed.sbatch"},
                              env);
    QVERIFY2(sc.code == 0, qPrintable(sc.out + sc.err));
    const Run yl = runProgram("yamllint",
                              {"--strict", "-d", "{extends: default, rules: {line-length: {max: 120}}}",
                               kCluster + "dataset-job.yaml", kCluster + "dataset-merge-job.yaml"},
                              env);
    QVERIFY2(yl.code == 0, qPrintable(yl.out + yl.err));
  }

  // the Slurm array's tasks, run here one after the other, and its merge: the one-process dataset
  void slurmArrayMakesTheOneProcessDataset() {
    QTemporaryDir dir;
    const Run whole =
        runPoise(QStringList{"dataset"} + kSmallDataset.split(' ') + QStringList{"--out", dir.filePath("whole")});
    QVERIFY2(whole.code == 0, qPrintable(whole.err));
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("POISE", qEnvironmentVariable("POISE_BINARY"));
    env.insert("OUT", dir.filePath("parts"));
    env.insert("DATASET_OPTIONS", kSmallDataset);
    env.insert("SHARDS", "3");
    for (int i = 0; i < 3; ++i) {
      env.insert("SLURM_ARRAY_TASK_ID", QString::number(i));
      const Run task = runProgram("bash", {kCluster + "dataset-array.sbatch"}, env);
      QVERIFY2(task.code == 0, qPrintable(task.err));
    }
    const Run merge = runProgram("bash", {kCluster + "dataset-merge.sbatch"}, env);
    QVERIFY2(merge.code == 0, qPrintable(merge.err));
    QCOMPARE(datasetContents(dir.filePath("parts/dataset")), datasetContents(dir.filePath("whole")));
    env.remove("SLURM_ARRAY_TASK_ID");
    const Run outside = runProgram("bash", {kCluster + "dataset-array.sbatch"}, env);
    QVERIFY(outside.code != 0);
    QVERIFY2(outside.err.contains("SLURM_ARRAY_TASK_ID: run as a Slurm array job (sbatch)"), qPrintable(outside.err));
  }

  // the Kubernetes Indexed Job as a real YAML parser reads it: its pods' command, run here for every
  // completion index with the manifest's environment, then the merge Job's: the one-process dataset
  void kubernetesIndexedJobMakesTheOneProcessDataset() {
    QTemporaryDir dir;
    const QString read =
        "import json, sys, yaml\n"
        "job = yaml.safe_load(open(sys.argv[1]))\n"
        "c = job['spec']['template']['spec']['containers'][0]\n"
        "print(json.dumps({'completions': job['spec'].get('completions', 1), 'mode': job['spec'].get('completionMode', "
        "''),"
        " 'command': c['command'] + c.get('args', []), 'env': {e['name']: e['value'] for e in c.get('env', [])}}))\n";
    const QProcessEnvironment system = QProcessEnvironment::systemEnvironment();
    const auto manifest = [&](const QString& file) {
      const Run r = runProgram("/usr/bin/python3", {"-c", read, kCluster + file}, system);
      if (r.code != 0) qFatal("%s", qPrintable(r.err));
      return QJsonDocument::fromJson(r.out.toUtf8()).object();
    };
    const QJsonObject job = manifest("dataset-job.yaml"), merge = manifest("dataset-merge-job.yaml");
    QCOMPARE(job["mode"].toString(), QString("Indexed"));
    const int completions = job["completions"].toInt();
    QCOMPARE(job["env"].toObject()["SHARDS"].toString().toInt(), completions);
    // the pods' environment, with the shared volume here and a small dataset
    QProcessEnvironment env = system;
    const QJsonObject vars = job["env"].toObject();
    for (auto it = vars.begin(); it != vars.end(); ++it) env.insert(it.key(), it.value().toString());
    env.insert("DATA", dir.filePath("volume"));
    env.insert("DATASET_OPTIONS", kSmallDataset);
    env.insert("PATH", QFileInfo(qEnvironmentVariable("POISE_BINARY")).absolutePath() + ":" + system.value("PATH"));
    QVERIFY(QDir().mkpath(dir.filePath("volume")));
    const QJsonArray command = job["command"].toArray();
    QStringList args;
    for (int k = 1; k < command.size(); ++k) args << command[k].toString();
    for (int i = 0; i < completions; ++i) {
      env.insert("JOB_COMPLETION_INDEX", QString::number(i));
      const Run pod = runProgram(command[0].toString(), args, env);
      QVERIFY2(pod.code == 0, qPrintable(pod.err));
    }
    const QJsonArray mergeCommand = merge["command"].toArray();
    QStringList mergeArgs;
    for (int k = 1; k < mergeCommand.size(); ++k) mergeArgs << mergeCommand[k].toString();
    const Run m = runProgram(mergeCommand[0].toString(), mergeArgs, env);
    QVERIFY2(m.code == 0, qPrintable(m.err));
    const Run whole =
        runPoise(QStringList{"dataset"} + kSmallDataset.split(' ') + QStringList{"--out", dir.filePath("whole")});
    QVERIFY2(whole.code == 0, qPrintable(whole.err));
    QCOMPARE(datasetContents(dir.filePath("volume/dataset")), datasetContents(dir.filePath("whole")));
  }

  void usageErrors() {
    QProcess p;
    p.setWorkingDirectory(QStringLiteral(POISE_SOURCE_DIR));
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    for (const char* v : {"WORLD_SIZE", "RANK", "SLURM_NTASKS", "SLURM_PROCID"}) env.remove(v);
    p.setProcessEnvironment(env);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            QStringList{"--no-gui", "train", "--distributed", "--data", data_, "--out", path("x.pt")});
    const Run r = finish(p);
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err,
             QString("poise train: --distributed: WORLD_SIZE is not set (nor SLURM_NTASKS): start every process "
                     "of the run with WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT, as torchrun and srun do\n"));
    env.insert("WORLD_SIZE", "2");
    env.insert("RANK", "2");
    p.setProcessEnvironment(env);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            QStringList{"--no-gui", "train", "--distributed", "--data", data_, "--out", path("x.pt")});
    const Run rank = finish(p);
    QCOMPARE(rank.code, 2);
    QCOMPARE(rank.err, QString("poise train: --distributed: RANK=\"2\": expected this process's rank, 0 to 1\n"));
    const Run timeout = runPoise({"train", "--data", data_, "--distributed-timeout", "5", "--out", path("x.pt")});
    QCOMPARE(timeout.err, QString("poise train: --distributed-timeout: only with --distributed\n"));
  }
};

QTEST_GUILESS_MAIN(TestCliDistributed)
#include "test_cli_distributed.moc"
