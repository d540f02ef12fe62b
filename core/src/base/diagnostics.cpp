#include "poise/diagnostics.h"

#include <algorithm>

namespace poise {

std::string Diagnostic::format() const {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!path.empty()) out += path + ": ";
  if (severity == Severity::Warning) out += "warning: ";
  return out + message;
}

void Diagnostics::error(std::string file, std::string path, std::string message) {
  items_.push_back({Severity::Error, std::move(file), std::move(path), std::move(message)});
}

void Diagnostics::warning(std::string file, std::string path, std::string message) {
  items_.push_back({Severity::Warning, std::move(file), std::move(path), std::move(message)});
}

void Diagnostics::append(const Diagnostics& other) {
  items_.insert(items_.end(), other.items_.begin(), other.items_.end());
}

bool Diagnostics::hasErrors() const { return errorCount() > 0; }

std::size_t Diagnostics::errorCount() const {
  return static_cast<std::size_t>(std::count_if(items_.begin(), items_.end(),
                                                [](const Diagnostic& d) { return d.severity == Severity::Error; }));
}

std::size_t Diagnostics::warningCount() const { return items_.size() - errorCount(); }

std::string Diagnostics::format() const {
  std::string out;
  for (const auto& d : items_) out += d.format() + "\n";
  return out;
}

InputError::InputError(Diagnostics d) : diagnostics_(std::move(d)) {
  text_ = diagnostics_.format();
  if (!text_.empty() && text_.back() == '\n') text_.pop_back();
}

InputError::InputError(const std::string& file, const std::string& message) {
  diagnostics_.error(file, "", message);
  text_ = diagnostics_.items().front().format();
}

}  // namespace poise
