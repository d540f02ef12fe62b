#include "training_panel.h"

#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPainter>
#include <QPainterPath>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "jobs/ml_jobs.h"
#include "poise/base/data_files.h"
#include "poise/base/diagnostics.h"
#include "poise/ml/diffusion_model.h"
#include "poise/placement/dataset.h"

namespace poise::gui {

LossPlot::LossPlot(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("trainingLossPlot"));
  setMinimumHeight(120);
}

void LossPlot::setLosses(std::vector<double> losses) {
  losses_ = std::move(losses);
  update();
}

void LossPlot::append(double loss) {
  losses_.push_back(loss);
  update();
}

void LossPlot::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), palette().base());
  const QRectF area = QRectF(rect()).adjusted(44, 8, -8, -22);
  p.setPen(palette().color(QPalette::Mid));
  p.drawRect(area);
  p.setPen(palette().color(QPalette::Text));
  if (losses_.empty()) {
    p.drawText(area, Qt::AlignCenter, tr("loss per epoch"));
    return;
  }
  double lo = *std::min_element(losses_.begin(), losses_.end()), hi = *std::max_element(losses_.begin(), losses_.end());
  lo = std::log10(std::max(lo, 1e-12));
  hi = std::log10(std::max(hi, 1e-12));
  if (hi - lo < 1e-6) hi = lo + 1e-6;
  const auto n = losses_.size();
  QPainterPath path;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = area.left() + area.width() * (n == 1 ? 0.5 : static_cast<double>(i) / static_cast<double>(n - 1));
    const double y = area.bottom() - area.height() * (std::log10(std::max(losses_[i], 1e-12)) - lo) / (hi - lo);
    if (i == 0)
      path.moveTo(x, y);
    else
      path.lineTo(x, y);
  }
  p.drawText(QRectF(0, area.top() - 6, 42, 14), Qt::AlignRight, QString::number(std::pow(10.0, hi), 'g', 3));
  p.drawText(QRectF(0, area.bottom() - 8, 42, 14), Qt::AlignRight, QString::number(std::pow(10.0, lo), 'g', 3));
  p.drawText(QRectF(area.left(), area.bottom() + 4, area.width(), 16), Qt::AlignCenter,
             tr("epoch 1 … %1 (loss, log scale)").arg(n));
  p.setPen(QPen(QColor(0x1e, 0x88, 0xe5), 1.6));
  p.drawPath(path);
}

// the planner dataset's fields: scenes, object, placements per scene, seed, folder and Generate
QGroupBox* TrainingPanel::createNewDatasetBox() {
  auto* newBox = new QGroupBox(tr("New Dataset"), this);
  newBox->setObjectName(QStringLiteral("trainingNewDataset"));
  newBox->setToolTip(tr("training data from the expert planner, as `poise --no-gui dataset` makes it"));
  auto* newForm = new QFormLayout(newBox);
  newScenes_ = new QLineEdit(QStringLiteral("table, cantilever, balance, shelf"), newBox);
  newScenes_->setObjectName(QStringLiteral("trainingNewScenes"));
  newScenes_->setToolTip(tr("comma-separated scene files, or shipped scenes' short names"));
  newObject_ = new QLineEdit(QStringLiteral("cube"), newBox);
  newObject_->setObjectName(QStringLiteral("trainingNewObject"));
  newObject_->setToolTip(tr("the object file, or a shipped object's short name"));
  newPerScene_ = new QSpinBox(newBox);
  newPerScene_->setObjectName(QStringLiteral("trainingNewPerScene"));
  newPerScene_->setRange(1, 100000);
  newPerScene_->setValue(800);
  newPerScene_->setToolTip(tr("valid placements per scene (the paper: 800)"));
  newSeed_ = new QSpinBox(newBox);
  newSeed_->setObjectName(QStringLiteral("trainingNewSeed"));
  newSeed_->setRange(0, 1000000000);
  newSeed_->setToolTip(tr("the same seed and parameters give byte-identical files"));
  auto* folderRow = new QHBoxLayout;
  newFolder_ = new QLineEdit(newBox);
  newFolder_->setObjectName(QStringLiteral("trainingNewFolder"));
  newFolder_->setPlaceholderText(tr("folder to write"));
  newFolderButton_ = new QPushButton(tr("…"), newBox);
  folderRow->addWidget(newFolder_, 1);
  folderRow->addWidget(newFolderButton_);
  generate_ = new QPushButton(tr("Generate"), newBox);
  generate_->setObjectName(QStringLiteral("trainingGenerate"));
  newForm->addRow(tr("scenes"), newScenes_);
  newForm->addRow(tr("object"), newObject_);
  newForm->addRow(tr("per scene"), newPerScene_);
  newForm->addRow(tr("seed"), newSeed_);
  newForm->addRow(tr("folder"), folderRow);
  newForm->addRow(generate_);
  return newBox;
}

// the training run's fields: the scene left out, epochs, seed, the beyond-the-paper options, the model file
QFormLayout* TrainingPanel::createTrainingForm() {
  auto* form = new QFormLayout;
  exclude_ = new QComboBox(this);
  exclude_->setObjectName(QStringLiteral("trainingExclude"));
  exclude_->setToolTip(tr("leave this scene out (leave-one-scene-out evaluation)"));
  epochs_ = new QSpinBox(this);
  epochs_->setObjectName(QStringLiteral("trainingEpochs"));
  epochs_->setRange(1, 1000000);
  epochs_->setValue(100);
  seed_ = new QSpinBox(this);
  seed_->setObjectName(QStringLiteral("trainingSeed"));
  seed_->setRange(0, 1000000000);
  seed_->setToolTip(tr("the same seed, data and options give the same model"));
  // a beyond-the-paper option: 0 ("off (the paper)") up to 1e6, one decimal
  const auto beyondThePaper = [this](const char* name, const QString& toolTip) {
    auto* box = new QDoubleSpinBox(this);
    box->setObjectName(QLatin1String(name));
    box->setRange(0, 1e6);
    box->setDecimals(1);
    box->setSpecialValueText(tr("off (the paper)"));
    box->setToolTip(toolTip);
    return box;
  };
  robustnessInput_ =
      beyondThePaper("trainingRobustnessInput", tr("beyond the paper: feed the encoder each context point's robustness "
                                                   "min(R, cap)/cap; the shipped models use 50 N (models/README.md)"));
  robustnessInput_->setSuffix(tr(" N"));
  minSnr_ = beyondThePaper("trainingMinSnr",
                           tr("beyond the paper: weight each example's error by min(SNR_t, γ)/γ so that the "
                              "low-noise steps, which set the final pose, count; the shipped models use 5 "
                              "(models/README.md)"));
  auto* outRow = new QHBoxLayout;
  output_ = new QLineEdit(this);
  output_->setObjectName(QStringLiteral("trainingOutput"));
  outputButton_ = new QPushButton(tr("…"), this);
  outputButton_->setObjectName(QStringLiteral("trainingOutputButton"));
  outRow->addWidget(output_, 1);
  outRow->addWidget(outputButton_);
  form->addRow(tr("leave out"), exclude_);
  form->addRow(tr("epochs"), epochs_);
  form->addRow(tr("seed"), seed_);
  form->addRow(tr("robustness input cap"), robustnessInput_);
  form->addRow(tr("min-SNR weighting γ"), minSnr_);
  form->addRow(tr("model file"), outRow);
  return form;
}

QHBoxLayout* TrainingPanel::createButtons() {
  auto* buttons = new QHBoxLayout;
  train_ = new QPushButton(tr("Train"), this);
  train_->setObjectName(QStringLiteral("trainingTrain"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("trainingCancel"));
  resume_ = new QPushButton(tr("Resume"), this);
  resume_->setObjectName(QStringLiteral("trainingResume"));
  resume_->setToolTip(tr("continue the model file's checkpoint (<model file>.ckpt) with these options"));
  buttons->addWidget(train_);
  buttons->addWidget(resume_);
  buttons->addWidget(cancel_);
  return buttons;
}

void TrainingPanel::connectControls() {
  connect(datasetButton_, &QPushButton::clicked, this, &TrainingPanel::chooseDataset);
  connect(outputButton_, &QPushButton::clicked, this, &TrainingPanel::chooseOutput);
  connect(train_, &QPushButton::clicked, this, &TrainingPanel::train);
  connect(resume_, &QPushButton::clicked, this, &TrainingPanel::resume);
  connect(generate_, &QPushButton::clicked, this, &TrainingPanel::generateDataset);
  connect(newFolderButton_, &QPushButton::clicked, this, &TrainingPanel::chooseDatasetFolder);
  connect(newFolder_, &QLineEdit::textChanged, this, &TrainingPanel::refresh);
  connect(cancel_, &QPushButton::clicked, this, &TrainingPanel::cancel);
  connect(output_, &QLineEdit::textChanged, this, &TrainingPanel::refresh);
  connect(exclude_, &QComboBox::currentIndexChanged, this, [this] {
    if (dataset_.isEmpty()) return;
    const QString name =
        exclude_->currentIndex() <= 0 ? QStringLiteral("all") : exclude_->currentText() + QStringLiteral("-out");
    output_->setText(QDir(dataset_).filePath(name + QStringLiteral(".pt")));
  });
}

TrainingPanel::TrainingPanel(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("trainingPanel"));
  auto* layout = new QVBoxLayout(this);
  datasetButton_ = new QPushButton(tr("Dataset Folder…"), this);
  datasetButton_->setObjectName(QStringLiteral("trainingDatasetButton"));
  layout->addWidget(datasetButton_);
  datasetInfo_ = new QLabel(tr("No dataset: choose a folder made by `poise --no-gui dataset`."), this);
  datasetInfo_->setObjectName(QStringLiteral("trainingDataset"));
  datasetInfo_->setWordWrap(true);
  layout->addWidget(datasetInfo_);
  layout->addWidget(createNewDatasetBox());
  layout->addLayout(createTrainingForm());
  layout->addLayout(createButtons());
  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("trainingProgress"));
  progress_->setRange(0, 1000);
  layout->addWidget(progress_);
  plot_ = new LossPlot(this);
  layout->addWidget(plot_);
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("trainingStatus"));
  status_->setWordWrap(true);
  layout->addWidget(status_);
  layout->addStretch(1);
  connectControls();
  refresh();
}

TrainingPanel::~TrainingPanel() {
  for (app::Job* job : std::initializer_list<app::Job*>{job_, datasetJob_}) {
    if (!job) continue;
    job->cancel();
    job->wait();
  }
}

bool TrainingPanel::setDataset(const QString& path, QString* error) {
  try {
    const Dataset data = readDataset(QFile::encodeName(path).toStdString());
    QStringList names;
    std::size_t placements = 0;
    for (const auto& s : data.scenes) {
      names << QString::fromStdString(s.name);
      placements += s.placements.size();
    }
    dataset_ = path;
    datasetInfo_->setText(tr("%1: %2 placements of %3 in %4")
                              .arg(QFileInfo(path).fileName())
                              .arg(placements)
                              .arg(QString::fromStdString(data.objectName), names.join(QStringLiteral(", "))));
    exclude_->clear();
    exclude_->addItem(tr("none (train on every scene)"));
    exclude_->addItems(names);
    exclude_->setCurrentIndex(0);
    output_->setText(QDir(path).filePath(QStringLiteral("all.pt")));
    refresh();
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
}

void TrainingPanel::setOutput(const QString& path) { output_->setText(path); }
QString TrainingPanel::output() const { return output_->text(); }
QString TrainingPanel::statusText() const { return status_->text(); }

void TrainingPanel::chooseDataset() {
  const QString path = QFileDialog::getExistingDirectory(this, tr("Dataset Folder"));
  if (path.isEmpty()) return;
  QString error;
  if (!setDataset(path, &error)) Q_EMIT message(tr("Cannot use the dataset: %1").arg(error));
}

void TrainingPanel::chooseOutput() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Model File"), output_->text(), tr("Poise models (*.pt)"));
  if (!path.isEmpty()) output_->setText(path);
}

void TrainingPanel::train() { startTraining(false); }
void TrainingPanel::resume() { startTraining(true); }

void TrainingPanel::startTraining(bool resume) {
  if (isBusy() || dataset_.isEmpty() || output_->text().isEmpty()) return;
  if (resume && !QFileInfo::exists(output_->text() + QStringLiteral(".ckpt"))) return;
  const ml::TrainOptions options = trainOptions();
  const QString excluded = exclude_->currentIndex() <= 0 ? QString() : exclude_->currentText();
  job_ = new app::TrainJob(dataset_, excluded, options, output_->text(), robustnessInput_->value(), resume, this);
  plot_->setLosses({});
  progress_->setValue(0);
  status_->setText(resume ? tr("Resuming %1.ckpt…").arg(QFileInfo(output_->text()).fileName()) : tr("Training…"));
  connect(job_, &app::Job::progress, this,
          [this](double f, const QString&) { progress_->setValue(static_cast<int>(std::lround(1000 * f))); });
  connect(job_, &app::TrainJob::epochDone, this, [this](int epoch, double loss, double lr, double seconds) {
    plot_->append(loss);
    status_->setText(tr("Epoch %1 of %2: loss %3, learning rate %4, %5 s")
                         .arg(epoch + 1)
                         .arg(epochs_->value())
                         .arg(loss, 0, 'g', 4)
                         .arg(lr, 0, 'g', 3)
                         .arg(seconds, 0, 'f', 2));
  });
  connect(job_, &app::Job::done, this, [this] {
    app::TrainJob* job = job_;
    job_ = nullptr;
    const QString path = job->outPath();
    switch (job->state()) {
      case app::Job::State::Finished:
        plot_->setLosses([&] {  // a resumed run's curve includes the epochs before it
          std::vector<double> losses;
          for (const auto& row : job->log()) losses.push_back(row.loss);
          return losses;
        }());
        status_->setText(tr("Trained %1 epochs, final loss %2: wrote %3")
                             .arg(job->log().size())
                             .arg(job->log().back().loss, 0, 'g', 4)
                             .arg(path));
        Q_EMIT message(tr("Model %1 trained").arg(QFileInfo(path).fileName()));
        Q_EMIT modelTrained(path);
        break;
      case app::Job::State::Cancelled:
        status_->setText(tr("Stopped after epoch %1; checkpoint %2.ckpt (Resume continues it, as does poise --no-gui "
                            "train --resume)")
                             .arg(job->log().empty() ? 0 : job->log().back().epoch + 1)
                             .arg(path));
        break;
      default:
        status_->setText(tr("Training failed: %1").arg(job->errorText()));
        break;
    }
    job->deleteLater();
    refresh();
  });
  refresh();
  job_->start();
}

void TrainingPanel::cancel() {
  if (job_) job_->cancel();
  if (datasetJob_) datasetJob_->cancel();
}

void TrainingPanel::setNewDataset(const QString& scenes, const QString& object, int perScene, int seed,
                                  const QString& folder) {
  newScenes_->setText(scenes);
  newObject_->setText(object);
  newPerScene_->setValue(perScene);
  newSeed_->setValue(seed);
  newFolder_->setText(folder);
}

void TrainingPanel::chooseDatasetFolder() {
  const QString path = QFileDialog::getExistingDirectory(this, tr("New Dataset Folder"));
  if (!path.isEmpty()) newFolder_->setText(path);
}

void TrainingPanel::generateDataset() {
  if (isBusy() || newFolder_->text().isEmpty()) return;
  DatasetConfig config;
  try {
    for (const QString& part : newScenes_->text().split(QLatin1Char(','), Qt::SkipEmptyParts)) {
      if (!part.trimmed().isEmpty())
        config.sceneFiles.push_back(resolveDataFile(part.trimmed().toStdString(), DataKind::Scene));
    }
    if (config.sceneFiles.empty()) throw std::invalid_argument("scenes: give at least one scene file or shipped name");
    config.objectFile = resolveDataFile(newObject_->text().trimmed().toStdString(), DataKind::Object);
  } catch (const InputError& e) {
    status_->setText(tr("Cannot make the dataset: %1").arg(QString::fromStdString(e.diagnostics().format())));
    return;
  } catch (const std::exception& e) {
    status_->setText(tr("Cannot make the dataset: %1").arg(QString::fromStdString(e.what())));
    return;
  }
  config.perScene = newPerScene_->value();
  config.seed = static_cast<std::uint64_t>(newSeed_->value());
  config.unitSize = std::min(50, config.perScene);
  datasetJob_ = new app::DatasetJob(config, newFolder_->text(), this);
  progress_->setValue(0);
  status_->setText(tr("Generating %1 placements in %2 scenes…")
                       .arg(config.perScene * static_cast<int>(config.sceneFiles.size()))
                       .arg(config.sceneFiles.size()));
  connect(datasetJob_, &app::Job::progress, this, [this](double f, const QString& stage) {
    progress_->setValue(static_cast<int>(std::lround(1000 * f)));
    if (!stage.isEmpty()) status_->setText(tr("Generating the dataset: %1").arg(stage));
  });
  connect(datasetJob_, &app::Job::done, this, [this] {
    app::DatasetJob* job = datasetJob_;
    datasetJob_ = nullptr;
    switch (job->state()) {
      case app::Job::State::Finished: {
        const DatasetRunSummary& s = job->summary();
        QString error;
        if (setDataset(job->outDir(), &error)) {
          status_->setText(tr("Dataset written (%1 units, %2 already there, %3 s): %4")
                               .arg(s.unitsDone)
                               .arg(s.unitsSkipped)
                               .arg(s.seconds, 0, 'f', 1)
                               .arg(job->outDir()));
        } else {
          status_->setText(tr("The dataset was written but cannot be read back: %1").arg(error));
        }
        break;
      }
      case app::Job::State::Cancelled:
        status_->setText(tr("Dataset cancelled; its finished work units stay in %1/units: Generate into the same "
                            "folder resumes it")
                             .arg(job->outDir()));
        break;
      default:
        status_->setText(tr("Cannot make the dataset: %1").arg(job->errorText()));
        break;
    }
    job->deleteLater();
    refresh();
  });
  refresh();
  datasetJob_->start();
}

ml::TrainOptions TrainingPanel::trainOptions() const {
  ml::TrainOptions options;
  options.epochs = epochs_->value();
  options.seed = static_cast<std::uint64_t>(seed_->value());
  options.minSnrGamma = minSnr_->value();
  return options;
}

bool TrainingPanel::waitIdle(int ms) {
  return app::processEventsUntil([this] { return !isBusy(); }, ms);
}

void TrainingPanel::refresh() {
  const bool idle = !isBusy();
  train_->setEnabled(idle && !dataset_.isEmpty() && !output_->text().isEmpty());
  const bool checkpoint = !output_->text().isEmpty() && QFileInfo::exists(output_->text() + QStringLiteral(".ckpt"));
  resume_->setEnabled(idle && !dataset_.isEmpty() && checkpoint);
  resume_->setToolTip(checkpoint
                          ? tr("continue %1.ckpt with these options").arg(QFileInfo(output_->text()).fileName())
                          : tr("no checkpoint beside the model file (a cancelled or interrupted run leaves one)"));
  cancel_->setEnabled(!idle);
  generate_->setEnabled(idle && !newFolder_->text().isEmpty());
  for (QWidget* w : std::initializer_list<QWidget*>{datasetButton_, exclude_, epochs_, seed_, robustnessInput_, minSnr_,
                                                    output_, outputButton_, newScenes_, newObject_, newPerScene_,
                                                    newSeed_, newFolder_, newFolderButton_}) {
    w->setEnabled(idle);
  }
}

}  // namespace poise::gui
