#pragma once
// A small declarative option parser for the headless commands: each command declares its options once,
// and --help text and usage errors come from that declaration.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "poise/statics/robustness.h"

namespace poise::cli {

/// Bad usage (unknown option, missing value, wrong number): exit code 2, message on stderr.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  OptionSpec() = default;
  OptionSpec(std::string name_, std::string valueName_, std::string help_, std::string defaultValue_ = {},
             bool repeatable_ = false)
      : name(std::move(name_)),
        valueName(std::move(valueName_)),
        help(std::move(help_)),
        defaultValue(std::move(defaultValue_)),
        repeatable(repeatable_) {}
  std::string name;       ///< without the leading "--"
  std::string valueName;  ///< "" for a flag
  std::string help;
  std::string defaultValue;              ///< shown in --help; "" for none
  bool repeatable = false;               ///< may be given several times (values())
  std::vector<std::string> completions;  ///< the words shell completion offers for its value ("" for none)
};

/// One command's declaration, as --help shows it (the manual page and shell completion are made from it).
struct CommandSpec {
  std::string usage, summary;
  std::vector<OptionSpec> options;
  std::size_t maxPositional = 0;
  std::string epilogue;  ///< a table after the options (e.g. the sampler's settings); "" for none
};

/// While one is alive on this thread, every CommandLine::parse that meets --help records its declaration.
class HelpCapture {
 public:
  HelpCapture();
  ~HelpCapture();
  HelpCapture(const HelpCapture&) = delete;
  HelpCapture& operator=(const HelpCapture&) = delete;
  std::vector<CommandSpec> specs;

 private:
  HelpCapture* previous_;
};

class CommandLine {
 public:
  /// `usage` is the synopsis after "poise --no-gui", e.g. "cloud <scene.json> --out <file.ply>".
  CommandLine(std::string usage, std::string summary, std::vector<OptionSpec> options, std::size_t minPositional,
              std::size_t maxPositional, std::string epilogue = {});

  /// Parses; returns false when --help was given (help() is then the text to print). Throws UsageError.
  bool parse(const std::vector<std::string>& args);
  /// Parses; true when --help was given, which is then printed on `out` (the command returns at once).
  bool helpPrinted(const std::vector<std::string>& args, std::ostream& out);
  std::string help() const;

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  /// every value of a repeatable option, in the order given
  std::vector<std::string> values(const std::string& name) const;
  std::string valueOr(const std::string& name, const std::string& fallback) const;
  /// required option: throws UsageError "missing --out <file>" if absent
  std::string required(const std::string& name) const;
  /// an output path (`path`, or option `name`'s value if `path` is empty): throws UsageError when it names
  /// the same existing file or folder as an input of the command — a positional argument or another
  /// option's value, except the options in `mayEqual` (e.g. train's --checkpoint and --resume)
  void checkOutput(const std::string& name, const std::string& path = {},
                   const std::vector<std::string>& mayEqual = {}) const;
  /// required(name) after checkOutput(name)
  std::string output(const std::string& name, const std::vector<std::string>& mayEqual = {}) const;
  /// integer / unsigned with range checks; throws UsageError naming the option and value
  long long integer(const std::string& name, long long fallback, long long min, long long max) const;
  /// a size bounded by an input limit (poise/base/limits.h): above `limit` a UsageError names the option, the
  /// limit and how to raise it
  std::size_t limited(const std::string& name, std::size_t fallback, std::size_t min, std::size_t limit,
                      std::size_t raised, const std::string& unit) const;
  /// a seed: any unsigned 64-bit integer
  std::uint64_t seed(const std::string& name, std::uint64_t fallback) const;
  /// `count` comma-separated finite numbers, e.g. --point 1,0,2.3; throws UsageError naming the option
  std::vector<double> numbers(const std::string& name, std::size_t count, const std::string& form) const;
  /// one finite number in [min, max] (`fallback` when the option is absent); UsageError
  /// "--name: expected <what> in [min, max], got <value>"
  double real(const std::string& name, double fallback, double min, double max,
              const std::string& what = "a number") const;

 private:
  const OptionSpec* find(const std::string& name) const;
  std::string usage_, summary_, epilogue_;
  std::vector<OptionSpec> options_;
  std::map<std::string, std::vector<std::string>> repeated_;
  std::size_t minPositional_, maxPositional_;
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
};

/// The options of one option struct T, each declared once: its --help row, whose default is the value in a
/// default-constructed T, and its range-checked parse into T's member (absent: the value already there).
template <class T>
class OptionTable {
 public:
  OptionTable& real(std::string name, std::string valueName, std::string help, double T::*member, double min,
                    double max) {
    rows_.push_back({{std::move(name), std::move(valueName), std::move(help), shown(T{}.*member)},
                     [member, min, max](const CommandLine& cl, const std::string& n, T& t) {
                       t.*member = cl.real(n, t.*member, min, max);
                     }});
    return *this;
  }
  OptionTable& integer(std::string name, std::string valueName, std::string help, int T::*member, int min, int max) {
    rows_.push_back({{std::move(name), std::move(valueName), std::move(help), shown(T{}.*member)},
                     [member, min, max](const CommandLine& cl, const std::string& n, T& t) {
                       t.*member = static_cast<int>(cl.integer(n, t.*member, min, max));
                     }});
    return *this;
  }
  /// a flag that turns the member on
  OptionTable& flag(std::string name, std::string help, bool T::*member) {
    rows_.push_back(
        {{std::move(name), "", std::move(help), ""},
         [member](const CommandLine& cl, const std::string& n, T& t) { t.*member = t.*member || cl.flag(n); }});
    return *this;
  }
  /// the --help rows, in declaration order
  std::vector<OptionSpec> rows() const {
    std::vector<OptionSpec> out;
    for (const auto& r : rows_) out.push_back(r.spec);
    return out;
  }
  /// `into` with every given option applied (UsageError naming the option for a value out of range)
  T parse(const CommandLine& cl, T into = T{}) const {
    for (const auto& r : rows_) r.parse(cl, r.spec.name, into);
    return into;
  }

 private:
  template <class V>
  static std::string shown(V value) {
    std::ostringstream s;
    s << value;
    return s.str();
  }
  struct Row {
    OptionSpec spec;
    std::function<void(const CommandLine&, const std::string&, T&)> parse;
  };
  std::vector<Row> rows_;
};

/// f(), with a SceneUnstable it throws named by the scene's file (main prints it, exit 1)
template <class F>
decltype(auto) namingScene(const std::string& file, F&& f) {
  try {
    return f();
  } catch (const SceneUnstable& e) {
    throw SceneUnstable(file + ": " + e.what());
  }
}

}  // namespace poise::cli
