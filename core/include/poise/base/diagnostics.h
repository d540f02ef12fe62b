#pragma once
// Diagnostics: every problem found in user input, with where it is and how to fix it.
#include <string>
#include <vector>

namespace poise {

enum class Severity { Warning, Error };

/// One problem in an input file. `path` is a JSON Pointer (e.g. "/bodies/2/mass") or empty for the file.
struct Diagnostic {
  Severity severity = Severity::Error;
  std::string file;     ///< file name as given by the user (may be empty for in-memory input)
  std::string path;     ///< JSON Pointer into the document, "" for the whole file
  std::string message;  ///< what is wrong, the value found and the fix

  /// "table.json: /bodies/2/mass: must be > 0 kg, got -1" (warnings get a "warning: " prefix).
  std::string format() const;
};

/// A list of diagnostics with helpers; errors and warnings are kept in the order found.
class Diagnostics {
 public:
  void error(std::string file, std::string path, std::string message);
  void warning(std::string file, std::string path, std::string message);
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  void append(const Diagnostics& other);

  bool hasErrors() const;
  std::size_t errorCount() const;
  std::size_t warningCount() const;
  const std::vector<Diagnostic>& items() const { return items_; }
  bool empty() const { return items_.empty(); }
  /// all diagnostics, one formatted line each
  std::string format() const;

 private:
  std::vector<Diagnostic> items_;
};

/// Thrown by functions that cannot return diagnostics (e.g. a missing file in a command); the message teaches.
class InputError : public std::exception {
 public:
  explicit InputError(Diagnostics d);
  explicit InputError(const std::string& file, const std::string& message);
  const char* what() const noexcept override { return text_.c_str(); }
  const Diagnostics& diagnostics() const { return diagnostics_; }

 private:
  Diagnostics diagnostics_;
  std::string text_;
};

/// A JSON library's exception text as a user's message, any other text as it is:
/// "[json.exception.parse_error.101] parse error at line 1, column 3: syntax error while parsing value -
/// invalid literal; last read: 'x'" becomes "not valid JSON: syntax error at line 1, column 3 (invalid
/// literal; last read: 'x')"; "key 'scenes' not found" becomes "missing field \"scenes\""; "type must be
/// string, but is number" becomes "expected a string, got a number".
std::string jsonErrorText(const std::string& what);

}  // namespace poise
