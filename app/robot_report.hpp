#pragma once
// What a report says about robots in the plane: the geometry the file declared (bodies, pairs,
// obstacles, so that `plot` can draw them without the problem file), each solution's
// violations between samples and its kind of behaviour (who passes whom on which side), and the
// summary lines about them.
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "coordkit/interval/analysis.hpp"

namespace coordkit::app {

// problem.geometry: null when the problem declares no bodies.
nlohmann::ordered_json geometry_json(const problems::CompiledGame& game);

// The winding of every pair of agents with 2-D positions: the angle the vector from a to b turns
// through over the horizon, in half-turns rounded to the nearest integer (+1: a half-turn
// counter-clockwise, as when two robots swap ends passing each other on their right). Solutions
// with the same winding for every pair behave alike; pairs are "a/b" in agent order.
std::vector<std::pair<std::string, int>> winding(const problems::CompiledGame& game,
                                                 std::span<const double> states);
std::string behaviour_key(const std::vector<std::pair<std::string, int>>& w);

// The summary's lines: solutions that pass through a body between samples, and the kinds of
// behaviour (empty when the problem has no geometry).
std::string robot_summary(const problems::CompiledGame& game, const interval::Analysis& a);

}  // namespace coordkit::app
