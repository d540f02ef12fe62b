#pragma once
// The sampler's settings as a form: a preset box and one editor per field of ml::samplerFields() (the
// declaration the CLI's --set, serve and the reports read), so the workbench offers every setting there is.
#include <QWidget>
#include <map>
#include <string>

#include "poise/ml/sampler_config.h"

class QComboBox;
class QToolButton;

namespace poise::gui {

class SamplerForm : public QWidget {
  Q_OBJECT
 public:
  explicit SamplerForm(QWidget* parent = nullptr);

  /// the form's values, on the preset the box names
  ml::SamplerConfig config() const;
  /// every editor and the preset box set from `c`
  void setConfig(const ml::SamplerConfig& c);
  /// the editor of field `key` (object name "sampler_<key>"), nullptr for none
  QWidget* editor(const std::string& key) const;
  /// config().validate()'s message, empty when the settings are consistent
  QString problem() const;

 Q_SIGNALS:
  void changed();

 private:
  void applyPreset(int index);
  // the editor of one field: a spin box in its range, a check box or a choice
  QWidget* makeEditor(const ml::SamplerField& f);
  void showDetails(bool shown);
  QComboBox* preset_;
  QToolButton* details_;
  QWidget* fields_;
  std::map<std::string, QWidget*> editors_;
  bool updating_ = false;
};

}  // namespace poise::gui
