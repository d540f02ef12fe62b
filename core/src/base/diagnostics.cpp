#include "poise/base/diagnostics.h"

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
  return static_cast<std::size_t>(
      std::count_if(items_.begin(), items_.end(), [](const Diagnostic& d) { return d.severity == Severity::Error; }));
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

std::string jsonErrorText(const std::string& what) {
  const std::string tag = "[json.exception.";
  if (what.compare(0, tag.size(), tag) != 0) return what;
  const auto close = what.find("] ");
  if (close == std::string::npos) return what;
  const std::string kind = what.substr(tag.size(), what.find('.', tag.size()) - tag.size());
  std::string text = what.substr(close + 2);
  if (kind == "parse_error") {
    // "parse error at line 1, column 3: syntax error while parsing value - invalid literal; last read: 'x'"
    const std::string at = "parse error at ", sep = ": syntax error while parsing ";
    if (text.compare(0, at.size(), at) == 0) {
      const auto colon = text.find(sep);
      const auto dash = text.find(" - ");
      if (colon != std::string::npos && dash != std::string::npos && dash > colon) {
        return "not valid JSON: syntax error at " + text.substr(at.size(), colon - at.size()) + " (" +
               text.substr(dash + 3) + ")";
      }
    }
    return "not valid JSON (" + text + ")";
  }
  if (kind == "out_of_range" && text.compare(0, 5, "key '") == 0 && text.size() > 15 &&
      text.compare(text.size() - 11, 11, "' not found") == 0) {
    return "missing field \"" + text.substr(5, text.size() - 16) + "\"";
  }
  if (kind == "type_error" && text.compare(0, 10, "type must ") == 0) {
    // "type must be string, but is number"
    const auto but = text.find(", but is ");
    if (but != std::string::npos) {
      auto article = [](const std::string& t) {
        return (std::string("aeiou").find(t.empty() ? 'x' : t[0]) != std::string::npos ? "an " : "a ") + t;
      };
      const std::string wanted = text.substr(13, but - 13), found = text.substr(but + 9);
      if (text.compare(10, 3, "be ") == 0) return "expected " + article(wanted) + ", got " + article(found);
    }
  }
  return text;
}

}  // namespace poise
