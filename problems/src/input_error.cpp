#include "coordkit/problems/input_error.hpp"

#include <algorithm>
#include <sstream>

namespace coordkit::problems {

namespace {

// The source line under an error and a caret under `caret`. A longer line than kExcerptWidth (a
// generated expression of 10^6 terms is one line) is cut to a window around the caret, with
// "..." where it was cut.
constexpr size_t kExcerptWidth = 100;
std::string with_caret(const std::string& text, int caret) {
  size_t at = caret < 0 ? 0 : static_cast<size_t>(caret);
  std::string shown = text;
  if (text.size() > kExcerptWidth) {
    const size_t begin =
        std::min(at > kExcerptWidth / 2 ? at - kExcerptWidth / 2 : 0, text.size() - kExcerptWidth);
    shown = text.substr(begin, kExcerptWidth);
    at -= std::min(at, begin);
    if (begin > 0) {
      shown = "..." + shown;
      at += 3;
    }
    if (begin + kExcerptWidth < text.size()) shown += "...";
  }
  return "\n    " + shown + "\n    " + std::string(at, ' ') + '^';
}

std::string rendered(const SourceLocation& w, int offset, const std::string& message) {
  std::ostringstream os;
  const int off = offset < 0 ? 0 : offset;
  if (w.known()) {
    os << w.file << ':' << w.line << ':' << (w.column + off) << ": error: " << message;
    const std::string& excerpt = w.line_text.empty() ? w.text : w.line_text;
    const int caret = w.line_text.empty() ? off : w.column - 1 + off;
    if (!excerpt.empty()) os << with_caret(excerpt, caret);
  } else {
    os << "error: " << (w.what.empty() ? std::string("model") : w.what) << ": " << message;
    if (!w.text.empty()) os << with_caret(w.text, off);
  }
  return os.str();
}
}  // namespace

InputError::InputError(const SourceLocation& where, int offset, const std::string& message)
    : std::runtime_error(rendered(where, offset, message)),
      file_(where.file),
      line_(where.line),
      column_(where.known() ? where.column + (offset < 0 ? 0 : offset) : 0),
      message_(message) {}

InputError::InputError(const std::string& file, int line, int column, const std::string& line_text,
                       const std::string& message)
    : std::runtime_error(render(file, line, column, line_text, column - 1, message)),
      file_(file),
      line_(line),
      column_(column),
      message_(message) {}

std::string InputError::render(const std::string& file, int line, int column,
                               const std::string& excerpt, int caret, const std::string& message) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line << ':' << column;
  os << ": error: " << message;
  if (!excerpt.empty() && caret >= 0) os << with_caret(excerpt, caret);
  return os.str();
}

}  // namespace coordkit::problems
