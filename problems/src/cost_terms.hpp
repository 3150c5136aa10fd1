#pragma once
// The built-in cost terms of problem files (`term:` in an objective): goal tracking, control
// effort, path tracking, lane keeping and speed keeping, written out as expressions of one
// agent's variables so that everything after the loader sees ordinary terms.
#include <string>
#include <vector>

#include "coordkit/problems/game.hpp"

namespace coordkit::problems {

struct CostTermArgs {
  std::string weight = "1";         // an expression
  std::string target;               // goal: "[2, 0]" or an agent vector parameter's name
  std::vector<std::string> path;    // track: data names of the reference, one per axis
  std::vector<std::string> normal;  // lane: the normal, as expressions
  std::string centre = "0";         // lane: normal . p = centre is the lane's centre line
  std::string speed;                // speed: the reference speed
};

// The term's expression text for agent `a` and the stages it is summed over by default;
// std::invalid_argument says what is missing or wrong (the caller adds the location).
struct CostTermText {
  std::string expression;
  StageSet default_stages;
};
CostTermText cost_term(const std::string& kind, const CostTermArgs& args, const AgentSpec& a);

// The kinds, for messages.
const char* cost_term_kinds();

}  // namespace coordkit::problems
