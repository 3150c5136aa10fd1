#include "cost_terms.hpp"

#include <stdexcept>

namespace coordkit::problems {

namespace {

// The agent's position components, or an error naming what the term needs.
const std::vector<std::string>& position_of(const AgentSpec& a, const std::string& kind) {
  const VectorSpec* p = a.position.empty() ? nullptr : a.find_vector(a.position);
  if (!p)
    throw std::invalid_argument("the term '" + kind + "' needs agent " + a.name +
                                "'s position: give it a model, or vectors and position: p");
  return p->components;
}

}  // namespace

const char* cost_term_kinds() { return "goal, effort, track, lane or speed"; }

CostTermText cost_term(const std::string& kind, const CostTermArgs& args, const AgentSpec& a) {
  const std::string w = "(" + args.weight + ") * ";
  const std::string at = a.name + ".";
  if (kind == "effort") {
    std::string sum;
    for (const auto& c : a.controls) sum += (sum.empty() ? "" : " + ") + at + c.name + "^2";
    if (sum.empty()) throw std::invalid_argument("agent " + a.name + " has no controls");
    return {w + "(" + sum + ")", StageSet::controls()};
  }
  if (kind == "goal") {
    position_of(a, kind);
    const std::string target = args.target.empty() ? "goal" : args.target;
    const std::string goal = target.front() == '[' ? target : at + target;
    return {w + "sq_norm(" + at + a.position + " - " + goal + ")", StageSet::final_stage()};
  }
  if (kind == "track") {
    const auto& p = position_of(a, kind);
    if (args.path.size() != p.size())
      throw std::invalid_argument(
          "the term 'track' needs 'path': one data name per axis of the "
          "position (" +
          std::to_string(p.size()) + ")");
    std::string sum;
    for (size_t k = 0; k < p.size(); ++k)
      sum += (k ? " + " : "") + std::string("(") + at + p[k] + " - " + args.path[k] + "[t])^2";
    return {w + "(" + sum + ")", StageSet::states()};
  }
  if (kind == "lane") {
    const auto& p = position_of(a, kind);
    if (args.normal.size() != p.size())
      throw std::invalid_argument(
          "the term 'lane' needs 'normal': one number per axis of the "
          "position (" +
          std::to_string(p.size()) + ")");
    std::string dot;
    for (size_t k = 0; k < p.size(); ++k)
      dot += (k ? " + " : "") + std::string("(") + args.normal[k] + ") * " + at + p[k];
    return {w + "(" + dot + " - (" + args.centre + "))^2", StageSet::states()};
  }
  if (kind == "speed") {
    if (args.speed.empty()) throw std::invalid_argument("the term 'speed' needs 'speed' (m/s)");
    if (a.has_variable("v"))
      return {w + "(" + at + "v - (" + args.speed + "))^2", StageSet::states()};
    if (a.find_vector("v"))
      return {w + "(sq_norm(" + at + "v) - (" + args.speed + ")^2)^2", StageSet::states()};
    throw std::invalid_argument("the term 'speed' needs a state v or a velocity vector v");
  }
  throw std::invalid_argument("unknown term '" + kind + "': expected " + cost_term_kinds());
}

}  // namespace coordkit::problems
