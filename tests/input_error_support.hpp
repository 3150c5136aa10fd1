#pragma once
// Checks that a problem file's error names the right line and column: the position of a piece of
// text in the file, the error's message and its caret.
#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"

namespace coordkit::test {

namespace cp = coordkit::problems;

// 1-based line and column of the first occurrence of `needle` in `text`.
inline std::pair<int, int> position_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  int line = 1, col = 1;
  for (size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

struct Failure {
  std::string message, what;
  int line = 0, column = 0;
};

inline Failure load_and_compile(const std::string& text) {
  try {
    const cp::Game game = cp::load_game_from_string(text, "game.yaml");
    coordkit::interval::file_settings(game);  // the analysis section's values
    cp::compile(game);
  } catch (const cp::InputError& e) {
    return {e.message(), e.what(), e.line(), e.column()};
  }
  ADD_FAILURE() << "no error";
  return {};
}

// Checks the error's message and that it points at `at` (+ offset columns) in `text`.
inline void expect_error(const std::string& text, const std::string& at, int offset,
                         const std::string& message_part) {
  const Failure f = load_and_compile(text);
  const auto [line, col] = position_of(text, at);
  EXPECT_EQ(f.line, line) << f.what;
  EXPECT_EQ(f.column, col + offset) << f.what;
  EXPECT_NE(f.message.find(message_part), std::string::npos) << f.what;
  EXPECT_EQ(f.what.rfind("game.yaml:" + std::to_string(line) + ":", 0), 0u) << f.what;
  EXPECT_NE(f.what.find('^'), std::string::npos) << "no caret in: " << f.what;
}

}  // namespace coordkit::test
