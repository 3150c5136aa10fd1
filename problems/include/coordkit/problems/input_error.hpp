#pragma once
// The one exception type for bad input: a problem file or a model built in C++ that cannot be
// used. It carries where (file, 1-based line and column) and what was expected, and renders the
// offending source line with a caret under the column.
#include <stdexcept>
#include <string>

namespace coordkit::problems {

// Where a piece of the model came from. `file` is empty for models built in C++; then `what`
// names the item ("objective term 2") and `text` holds the expression.
struct SourceLocation {
  std::string file;
  int line = 0;           // 1-based; 0 when unknown
  int column = 0;         // 1-based column of the first character of `text` in the file
  std::string line_text;  // the whole source line, for the excerpt
  std::string what;       // human name of the item
  std::string text;       // the expression text, when the item is an expression
  bool known() const { return line > 0; }
  // A location that only names the item (models built in C++).
  static SourceLocation named(std::string item) {
    SourceLocation w;
    w.what = std::move(item);
    return w;
  }
};

class InputError : public std::runtime_error {
 public:
  // `offset`: 0-based character offset inside where.text (or -1: point at the item itself).
  InputError(const SourceLocation& where, int offset, const std::string& message);
  InputError(const std::string& file, int line, int column, const std::string& line_text,
             const std::string& message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& message() const { return message_; }

 private:
  static std::string render(const std::string& file, int line, int column,
                            const std::string& excerpt, int caret, const std::string& message);
  std::string file_;
  int line_ = 0, column_ = 0;
  std::string message_;
};

}  // namespace coordkit::problems
