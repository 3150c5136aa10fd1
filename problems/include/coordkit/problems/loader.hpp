#pragma once
// Loads a YAML problem file (docs/problem-format.md) into a Game. The only code that knows YAML.
// Every error is an InputError naming file, line, column and what was expected.
#include <string>

#include "coordkit/problems/game.hpp"
#include "coordkit/problems/mcp_model.hpp"

namespace coordkit::problems {

// Reads and validates the file; references inside expressions are checked by compile().
Game load_game(const std::string& path);
// Same, from text; `name` stands for the file name in messages.
Game load_game_from_string(const std::string& text, const std::string& name = "<string>");

// `kind: mcp` files: variables with bounds and a function F each (docs/problem-format.md).
McpModel load_mcp(const std::string& path);
McpModel load_mcp_from_string(const std::string& text, const std::string& name = "<string>");
// "game" (the default) or "mcp", from the file's `kind` key; InputError if unreadable.
std::string problem_kind(const std::string& path);

}  // namespace coordkit::problems
