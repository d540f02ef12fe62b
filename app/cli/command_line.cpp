#include "cli/command_line.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "poise/base/limits.h"

namespace poise::cli {
namespace {
thread_local HelpCapture* gCapture = nullptr;
}  // namespace

HelpCapture::HelpCapture() : previous_(gCapture) { gCapture = this; }
HelpCapture::~HelpCapture() { gCapture = previous_; }

CommandLine::CommandLine(std::string usage, std::string summary, std::vector<OptionSpec> options,
                         std::size_t minPositional, std::size_t maxPositional, std::string epilogue)
    : usage_(std::move(usage)),
      summary_(std::move(summary)),
      epilogue_(std::move(epilogue)),
      options_(std::move(options)),
      minPositional_(minPositional),
      maxPositional_(maxPositional) {}

const OptionSpec* CommandLine::find(const std::string& name) const {
  for (const auto& o : options_) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

bool CommandLine::helpPrinted(const std::vector<std::string>& args, std::ostream& out) {
  if (parse(args)) return false;
  out << help();
  return true;
}

bool CommandLine::parse(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      if (gCapture != nullptr) gCapture->specs.push_back({usage_, summary_, options_, maxPositional_, epilogue_});
      return false;
    }
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2), value;
      const auto eq = name.find('=');
      const bool inlineValue = eq != std::string::npos;
      if (inlineValue) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const OptionSpec* spec = find(name);
      if (!spec) throw UsageError("unknown option --" + name + "\nusage: poise --no-gui " + usage_ + " (see --help)");
      if (spec->valueName.empty()) {
        if (inlineValue) throw UsageError("option --" + name + " takes no value");
        values_[name] = "1";
      } else {
        if (!inlineValue) {
          if (i + 1 >= args.size()) throw UsageError("option --" + name + " needs a value " + spec->valueName);
          value = args[++i];
        }
        if (spec->repeatable) {
          repeated_[name].push_back(value);
          values_[name] = value;
          continue;
        }
        // only a repeatable option takes a list by repetition: a second value would silently replace the first
        if (const auto it = values_.find(name); it != values_.end()) {
          throw UsageError("option --" + name + " given twice (\"" + it->second + "\", then \"" + value +
                           "\"); give it once");
        }
        values_[name] = value;
      }
    } else {
      positional_.push_back(a);
    }
  }
  if (positional_.size() < minPositional_ || positional_.size() > maxPositional_) {
    throw UsageError("wrong number of arguments (" + std::to_string(positional_.size()) + ")\nusage: poise --no-gui " +
                     usage_ + " (see --help)");
  }
  return true;
}

std::string CommandLine::help() const {
  std::string out = "usage: poise --no-gui " + usage_ + "\n\n" + summary_ + "\n";
  if (!options_.empty()) out += "\noptions:\n";
  for (const auto& o : options_) {
    std::string left = "  --" + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
    if (left.size() < 26)
      left.resize(26, ' ');
    else
      left += "  ";
    out += left + o.help + (o.defaultValue.empty() ? "" : " (default: " + o.defaultValue + ")") + "\n";
  }
  out += "  --help                  show this help\n";
  if (!epilogue_.empty()) out += "\n" + epilogue_;
  return out;
}

std::vector<std::string> CommandLine::values(const std::string& name) const {
  const auto it = repeated_.find(name);
  return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

bool CommandLine::flag(const std::string& name) const { return values_.count(name) > 0; }

std::optional<std::string> CommandLine::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string CommandLine::valueOr(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

void CommandLine::checkOutput(const std::string& name, const std::string& path,
                              const std::vector<std::string>& mayEqual) const {
  const std::string target = path.empty() ? valueOr(name, "") : path;
  struct stat out {};
  if (target.empty() || ::stat(target.c_str(), &out) != 0) return;  // not there yet: no input can be it
  auto same = [&](const std::string& input) {
    struct stat in {};
    return ::stat(input.c_str(), &in) == 0 && in.st_dev == out.st_dev && in.st_ino == out.st_ino;
  };
  auto refuse = [&](const std::string& what) {
    throw UsageError("--" + name + " " + target + ": is also " + what +
                     " of this command; writing it would replace that input. Choose another output path.");
  };
  for (const auto& p : positional_) {
    if (same(p)) refuse("the input " + p);
  }
  for (const auto& [option, value] : values_) {
    if (option == name || std::find(mayEqual.begin(), mayEqual.end(), option) != mayEqual.end()) continue;
    if (same(value)) refuse("--" + option + " " + value);
  }
}

std::string CommandLine::output(const std::string& name, const std::vector<std::string>& mayEqual) const {
  const std::string path = required(name);
  checkOutput(name, path, mayEqual);
  return path;
}

std::string CommandLine::required(const std::string& name) const {
  auto v = value(name);
  if (!v) {
    const OptionSpec* spec = find(name);
    throw UsageError("missing --" + name + (spec ? " " + spec->valueName : std::string()) + "\nusage: poise --no-gui " +
                     usage_ + " (see --help)");
  }
  return *v;
}

double CommandLine::real(const std::string& name, double fallback, double min, double max,
                         const std::string& what) const {
  if (!value(name)) return fallback;
  const double v = numbers(name, 1, what)[0];
  if (!(v >= min && v <= max)) {
    std::ostringstream msg;
    msg << "--" << name << ": expected " << what << " in [" << min << ", " << max << "], got " << *value(name);
    throw UsageError(msg.str());
  }
  return v;
}

long long CommandLine::integer(const std::string& name, long long fallback, long long min, long long max) const {
  auto v = value(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  const long long x = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || errno == ERANGE) {
    throw UsageError("--" + name + ": expected an integer, got \"" + *v + "\"");
  }
  if (x < min || x > max) {
    throw UsageError("--" + name + ": must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                     *v);
  }
  return x;
}

std::size_t CommandLine::limited(const std::string& name, std::size_t fallback, std::size_t min, std::size_t limit,
                                 std::size_t raised, const std::string& unit) const {
  const long long x = integer(name, static_cast<long long>(fallback), static_cast<long long>(min),
                              std::numeric_limits<long long>::max());
  if (static_cast<unsigned long long>(x) > limit) {
    throw UsageError("--" + name + ": " + aboveLimit(static_cast<std::size_t>(x), limit, raised, unit));
  }
  return static_cast<std::size_t>(x);
}

std::uint64_t CommandLine::seed(const std::string& name, std::uint64_t fallback) const {
  auto v = value(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  const unsigned long long x = std::strtoull(v->c_str(), &end, 10);
  if (v->empty() || (*v)[0] == '-' || (*v)[0] == '+' || *end != '\0' || errno == ERANGE) {
    throw UsageError("--" + name + ": expected an unsigned integer below 2^64, got \"" + *v + "\"");
  }
  return static_cast<std::uint64_t>(x);
}

std::vector<double> CommandLine::numbers(const std::string& name, std::size_t count, const std::string& form) const {
  const std::string text = required(name);
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') {
      throw UsageError("--" + name + ": expected " + std::to_string(count) + " comma-separated numbers " + form +
                       ", got \"" + text + "\"");
    }
    if (!std::isfinite(v)) throw UsageError("--" + name + ": numbers must be finite, got \"" + item + "\"");
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() != count) {
    throw UsageError("--" + name + ": expected " + std::to_string(count) + " comma-separated numbers " + form +
                     ", got \"" + text + "\"");
  }
  return out;
}

}  // namespace poise::cli
