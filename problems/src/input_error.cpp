#include "coordkit/problems/input_error.hpp"

#include <sstream>

namespace coordkit::problems {

namespace {
std::string rendered(const SourceLocation& w, int offset, const std::string& message) {
  std::ostringstream os;
  const int off = offset < 0 ? 0 : offset;
  if (w.known()) {
    os << w.file << ':' << w.line << ':' << (w.column + off) << ": error: " << message;
    const std::string& excerpt = w.line_text.empty() ? w.text : w.line_text;
    const int caret = w.line_text.empty() ? off : w.column - 1 + off;
    if (!excerpt.empty()) os << "\n    " << excerpt << "\n    " << std::string(caret, ' ') << '^';
  } else {
    os << "error: " << (w.what.empty() ? std::string("model") : w.what) << ": " << message;
    if (!w.text.empty()) os << "\n    " << w.text << "\n    " << std::string(off, ' ') << '^';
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
  if (!excerpt.empty() && caret >= 0)
    os << "\n    " << excerpt << "\n    " << std::string(caret, ' ') << '^';
  return os.str();
}

}  // namespace coordkit::problems
