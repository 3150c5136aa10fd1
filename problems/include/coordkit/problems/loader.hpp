#pragma once
// Loads a YAML problem file (docs/problem-format.md) into a Game. The only code that knows YAML.
// Every error is an InputError naming file, line, column and what was expected.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coordkit/problems/game.hpp"
#include "coordkit/problems/mcp_model.hpp"

namespace coordkit::problems {

// What the command line changes in a file before anything in it is evaluated, so that bounds,
// initial values, ranges and derived parameters all see the new values.
struct LoadOptions {
  // NAME -> an expression of numbers, T and the parameters defined before NAME ("6/T"); it
  // replaces the file's definition of NAME, and later parameters that use NAME follow it.
  std::vector<std::pair<std::string, std::string>> parameters;
  std::optional<int> horizon;  // replaces the file's T
};

// Reads and validates the file; references inside expressions are checked by compile().
Game load_game(const std::string& path, const LoadOptions& options = {});
// Same, from text; `name` stands for the file name in messages.
Game load_game_from_string(const std::string& text, const std::string& name = "<string>",
                           const LoadOptions& options = {});

// `kind: mcp` files: variables with bounds and a function F each (docs/problem-format.md).
McpModel load_mcp(const std::string& path);
McpModel load_mcp_from_string(const std::string& text, const std::string& name = "<string>");
// "game" (the default) or "mcp", from the file's `kind` key; InputError if unreadable.
std::string problem_kind(const std::string& path);

}  // namespace coordkit::problems
