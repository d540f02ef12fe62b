#include "sampler_form.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>
#include <cmath>
#include <limits>

namespace poise::gui {

namespace {

using Kind = ml::SamplerFieldKind;

// the tooltip: what it does, its range and unit, both presets' values
QString tipOf(const ml::SamplerField& f) {
  QString range;
  if (f.kind == Kind::Real || f.kind == Kind::Integer) {
    range = QObject::tr(" Range %1 to %2%3.")
                .arg(f.min, 0, 'g', 6)
                .arg(f.max, 0, 'g', 6)
                .arg(f.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(f.unit));
  }
  const auto shown = [&f](double v) { return QString::fromStdString(ml::samplerValueText(f, v)); };
  return QObject::tr("%1.%2 poise preset: %3, paper preset: %4. (--set %5=…)")
      .arg(QString::fromStdString(f.help), range, shown(f.poise), shown(f.paper), QString::fromStdString(f.key));
}

// decimals enough for the smaller of the presets' non-zero values, two more to adjust it by
int decimalsOf(const ml::SamplerField& f) {
  double smallest = 1;
  for (double v : {f.paper, f.poise}) {
    if (v > 0) smallest = std::min(smallest, v);
  }
  return std::clamp(static_cast<int>(std::ceil(-std::log10(smallest))) + 2, 2, 8);
}

}  // namespace

SamplerForm::SamplerForm(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* top = new QFormLayout;
  top->setContentsMargins(0, 0, 0, 0);
  preset_ = new QComboBox(this);
  preset_->setObjectName(QStringLiteral("samplerPreset"));
  for (const auto& name : ml::SamplerConfig::presetNames()) {
    preset_->addItem(name == "poise" ? tr("poise (the best measured)") : tr("paper (the paper's method)"),
                     QString::fromStdString(name));
  }
  preset_->setToolTip(
      tr("the whole sampler configuration: poise — guidance on the clean estimate with the "
         "corrections onto the support (the default) — or the paper's method; the settings below "
         "start from it (`--preset`)"));
  details_ = new QToolButton(this);
  details_->setObjectName(QStringLiteral("samplerDetails"));
  details_->setCheckable(true);
  details_->setText(tr("settings"));
  details_->setToolTip(tr("show every sampler setting (`--set KEY=VALUE`)"));
  auto* row = new QHBoxLayout;
  row->addWidget(preset_, 1);
  row->addWidget(details_);
  top->addRow(tr("sampler"), row);
  layout->addLayout(top);

  fields_ = new QWidget(this);
  auto* form = new QFormLayout(fields_);
  form->setContentsMargins(0, 0, 0, 0);
  std::string group;
  for (const ml::SamplerField& f : ml::samplerFields()) {
    if (f.group != group) {
      group = f.group;
      auto* heading =
          new QLabel(QStringLiteral("<b>%1</b>").arg(QString::fromStdString(group).toHtmlEscaped()), fields_);
      form->addRow(heading);
    }
    QWidget* w = makeEditor(f);
    w->setObjectName(QStringLiteral("sampler_%1").arg(QString::fromStdString(f.key)));
    w->setToolTip(tipOf(f));
    QString label = QString::fromStdString(f.key);
    label.replace(QLatin1Char('_'), QLatin1Char(' '));
    if (!f.unit.empty()) label += QStringLiteral(" (%1)").arg(QString::fromStdString(f.unit));
    form->addRow(label, w);
    editors_[f.key] = w;
  }
  layout->addWidget(fields_);
  showDetails(false);
  connect(details_, &QToolButton::toggled, this, [this](bool on) { showDetails(on); });
  connect(preset_, &QComboBox::currentIndexChanged, this, [this](int i) {
    if (!updating_) applyPreset(i);
  });
  setConfig(ml::SamplerConfig{});
}

QWidget* SamplerForm::makeEditor(const ml::SamplerField& f) {
  const auto edited = [this] {
    if (!updating_) Q_EMIT changed();
  };
  switch (f.kind) {
    case Kind::Real: {
      auto* box = new QDoubleSpinBox(fields_);
      box->setDecimals(decimalsOf(f));
      box->setRange(f.min, f.max);
      box->setSingleStep(f.max <= 1 ? 0.05 : 0.1);
      connect(box, &QDoubleSpinBox::valueChanged, this, edited);
      return box;
    }
    case Kind::Integer: {
      auto* box = new QSpinBox(fields_);
      box->setRange(static_cast<int>(f.min),
                    static_cast<int>(std::min<double>(f.max, std::numeric_limits<int>::max())));
      connect(box, &QSpinBox::valueChanged, this, edited);
      return box;
    }
    case Kind::Flag: {
      auto* box = new QCheckBox(fields_);
      connect(box, &QCheckBox::toggled, this, edited);
      return box;
    }
    case Kind::Choice:
      break;
  }
  auto* box = new QComboBox(fields_);
  for (const auto& c : f.choices) box->addItem(QString::fromStdString(c));
  connect(box, &QComboBox::currentIndexChanged, this, edited);
  return box;
}

void SamplerForm::showDetails(bool shown) {
  fields_->setVisible(shown);
  details_->setArrowType(shown ? Qt::DownArrow : Qt::RightArrow);
}

void SamplerForm::applyPreset(int index) {
  setConfig(ml::SamplerConfig::preset(preset_->itemData(index).toString().toStdString()));
  Q_EMIT changed();
}

ml::SamplerConfig SamplerForm::config() const {
  ml::SamplerConfig c = ml::SamplerConfig::preset(preset_->currentData().toString().toStdString());
  for (const ml::SamplerField& f : ml::samplerFields()) {
    QWidget* w = editors_.at(f.key);
    std::string text;
    if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) {
      text = QString::number(d->value(), 'g', 17).toStdString();
    } else if (auto* i = qobject_cast<QSpinBox*>(w)) {
      text = std::to_string(i->value());
    } else if (auto* b = qobject_cast<QCheckBox*>(w)) {
      text = b->isChecked() ? "true" : "false";
    } else if (auto* k = qobject_cast<QComboBox*>(w)) {
      text = k->currentText().toStdString();
    }
    c.set(f.key, text);
  }
  return c;
}

void SamplerForm::setConfig(const ml::SamplerConfig& c) {
  updating_ = true;
  preset_->setCurrentIndex(preset_->findData(QString::fromStdString(c.presetName)));
  for (const ml::SamplerField& f : ml::samplerFields()) {
    QWidget* w = editors_.at(f.key);
    const double v = c.value(f.key);
    if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) {
      d->setValue(v);
    } else if (auto* i = qobject_cast<QSpinBox*>(w)) {
      i->setValue(static_cast<int>(v));
    } else if (auto* b = qobject_cast<QCheckBox*>(w)) {
      b->setChecked(v != 0);
    } else if (auto* k = qobject_cast<QComboBox*>(w)) {
      k->setCurrentIndex(static_cast<int>(v));
    }
  }
  updating_ = false;
}

QWidget* SamplerForm::editor(const std::string& key) const {
  const auto it = editors_.find(key);
  return it == editors_.end() ? nullptr : it->second;
}

QString SamplerForm::problem() const {
  try {
    config().validate();
    return {};
  } catch (const std::invalid_argument& e) {
    return QString::fromStdString(e.what());
  }
}

}  // namespace poise::gui
