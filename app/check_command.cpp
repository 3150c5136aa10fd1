// coordkit check FILE: load, validate, compile; print the structure of the compiled game.
#include <algorithm>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/model_mcp.hpp"
#include "report.hpp"
#include "settings_options.hpp"

namespace coordkit::app {

namespace {

// Where a function of the language is not differentiable (coordkit uses an element of the
// generalised gradient there).
const char* nonsmooth_where(const std::string& f) {
  if (f == "abs") return " (at 0)";
  if (f == "min" || f == "max") return " (where its arguments tie)";
  if (f == "hypot") return " (at (0, 0))";
  return "";
}

std::string describe(const problems::Game& game, const problems::CompiledGame& cg) {
  using problems::ConstraintKind;
  std::ostringstream os;
  os << "problem: " << (game.name.empty() ? "(unnamed)" : game.name) << '\n';
  os << "horizon: T = " << cg.horizon() << ", formulation: " << to_string(cg.formulation()) << ", "
     << (cg.is_team_game() ? "team objective" : "one objective per agent (general-sum)") << '\n';
  os << "parameters:";
  if (cg.parameters().empty()) os << " none";
  for (const auto& [n, v] : cg.parameters()) os << ' ' << n << " = " << v << ';';
  os << '\n';
  os << "agents: " << cg.num_agents() << '\n';
  for (size_t i = 0; i < game.agents.size(); ++i) {
    const auto& a = game.agents[i];
    os << "  " << a.name;
    if (!a.type.empty()) os << " (type " << a.type << ")";
    os << ": " << cg.agent_variables(static_cast<int>(i)).size() << " decision variables;";
    os << " controls";
    for (const auto& c : a.controls) os << ' ' << c.name;
    if (a.controls.empty()) os << " none";
    os << "; states";
    for (const auto& s : a.states) os << ' ' << s.name;
    if (a.states.empty()) os << " none";
    if (!a.states.empty())
      os << (cg.formulation() == problems::Formulation::Substituted ? " (eliminated)"
                                                                    : " (variables at 2..T+1)");
    os << '\n';
  }
  os << "variables: " << cg.num_variables() << '\n';
  std::map<std::string, int> by_origin;
  int shared = 0, priv = 0, ineq = 0, eq = 0;
  for (const auto& c : cg.constraints()) {
    (c.shared() ? shared : priv)++;
    (c.kind == ConstraintKind::Inequality ? ineq : eq)++;
    by_origin[to_string(c.origin)]++;
  }
  os << "constraints: " << cg.num_constraints() << " (" << shared << " shared, " << priv
     << " private; " << ineq << " inequalities, " << eq << " equalities)";
  for (const auto& [o, k] : by_origin) os << "; " << k << ' ' << o;
  if (cg.stats().constant_constraints_dropped)
    os << "; " << cg.stats().constant_constraints_dropped
       << " constant instances dropped (they depend on no decision variable and hold)";
  os << '\n';
  // Per user constraint as compiled (the file's, then its collisions and obstacles): instances,
  // stages and sharing; the instances of a loop or of a geometric entry (NAME/a, NAME/a/b)
  // together.
  std::vector<std::string> names;
  std::map<std::string, std::vector<const problems::ConstraintInfo*>> instances;
  std::map<std::string, std::set<std::string>> members;
  for (const auto& c : cg.constraints()) {
    if (c.origin != problems::ConstraintOrigin::User) continue;
    const auto slash = c.name.find('/');
    const std::string base = c.name.substr(0, slash);
    if (!instances.count(base)) names.push_back(base);
    instances[base].push_back(&c);
    if (slash != std::string::npos) members[base].insert(c.name.substr(slash + 1));
  }
  for (const auto& name : names) {
    const auto& list = instances[name];
    const auto shared =
        std::count_if(list.begin(), list.end(), [](auto* c) { return c->shared(); });
    const auto spec = std::find_if(game.constraints.begin(), game.constraints.end(),
                                   [&](const auto& s) { return s.name == list.front()->name; });
    int first = list.front()->stage, last = first;
    for (const auto* c : list) first = std::min(first, c->stage), last = std::max(last, c->stage);
    std::string label = name;
    if (members.count(name)) {
      const auto& m = members[name];
      label = name + "/" + *m.begin();
      if (m.size() == 2) label += ", " + name + "/" + *m.rbegin();
      if (m.size() > 2) label += " ... (" + std::to_string(m.size()) + " of them)";
    }
    os << "  " << label << ": " << list.size() << " instances over "
       << (spec != game.constraints.end()
               ? spec->stages.to_string()
               : "stages " + std::to_string(first) + ".." + std::to_string(last))
       << ", "
       << (shared == static_cast<long>(list.size()) ? "shared"
                                                    : (shared == 0 ? "private" : "mixed"))
       << '\n';
  }
  size_t bounded = 0;
  for (const auto& v : cg.variables())
    if (std::isfinite(v.bounds.lower) || std::isfinite(v.bounds.upper)) ++bounded;
  os << "variable bounds: " << bounded << " of " << cg.num_variables() << " variables bounded\n";
  os << "derivative nonzeros: gradient " << cg.gradient_pattern().nnz() << ", constraint Jacobian "
     << cg.jacobian_pattern().nnz() << ", Lagrangian Hessian " << cg.hessian_pattern().nnz()
     << " (lower triangle)\n";
  os << "compiled: " << cg.stats().graph_nodes << " graph nodes; tape instructions: values "
     << cg.stats().value_instructions << ", first order " << cg.stats().first_order_instructions
     << ", Hessian " << cg.stats().hessian_instructions << "; the MCP: F "
     << cg.stats().mcp_function_instructions << ", its Jacobian "
     << cg.stats().mcp_jacobian_instructions << " more (" << cg.mcp_jacobian_pattern().nnz()
     << " nonzeros)\n";
  os << "non-smooth functions:";
  if (cg.nonsmooth_functions().empty()) os << " none";
  for (const auto& f : cg.nonsmooth_functions()) os << ' ' << f << nonsmooth_where(f);
  os << '\n';
  os << general_sum_note(cg);
  return os.str();
}

// The names in the starts and `solutions:` are the MCP's components (an InputError at the name
// otherwise): solve would reject them only when it runs.
void check_points(const std::vector<problems::NamedPoint>& starts,
                  const std::vector<problems::NamedPoint>& solutions,
                  const std::vector<std::string>& labels) {
  const std::vector<double> zeros(labels.size(), 0.0);
  for (const auto& start : starts) start.over(labels, zeros);
  for (const auto& sol : solutions) sol.over(labels, zeros);
}

}  // namespace

int run_check(const std::vector<std::string>& args) {
  po::options_description d("coordkit check options");
  d.add_options()("file", po::value<std::vector<std::string>>()->required(), "problem file(s)");
  add_compile_options(d);
  po::positional_options_description pos;
  pos.add("file", -1);
  po::variables_map vm;
  if (!parse_command_line(args, d, pos,
                          "usage: coordkit check FILE... [--param NAME=VALUE] [--formulation F]\n"
                          "Loads, validates and compiles each problem file and prints its agents,\n"
                          "variables, constraints, derivative nonzeros and non-smooth functions.\n"
                          "Exit code 1 names the first file with an error (file:line:column).",
                          vm))
    return kOk;
  const auto options = compile_options(vm);
  const auto files = vm["file"].as<std::vector<std::string>>();
  for (size_t i = 0; i < files.size(); ++i) {
    if (problems::problem_kind(files[i]) == "mcp") {
      const problems::McpModel model = problems::load_mcp(files[i]);
      interval::file_settings(model);  // the analysis section's keys, types and ranges
      const problems::CompiledMcpModel m = problems::compile(model);
      check_points(model.starts, model.solutions, solvers::ModelMcp(m).component_labels());
      size_t bounded = 0;
      std::set<std::string> nonsmooth;
      for (const auto& v : model.variables) {
        bounded += std::isfinite(v.bounds.lower) || std::isfinite(v.bounds.upper) ? 1 : 0;
        problems::for_each_node(v.function, [&](const problems::ExprNode& e) {
          if (e.kind == problems::ExprNode::Kind::Apply && problems::is_nonsmooth(e.op))
            nonsmooth.insert(problems::to_string(e.op));
        });
      }
      std::cout << (i ? "\n" : "") << "file: " << files[i]
                << "\nproblem: " << (m.name().empty() ? "(unnamed)" : m.name())
                << " (kind: mcp)\nvariables: " << m.dimension() << " (" << bounded << " bounded)\n";
      // Each variable with its box, as the MCP pairs it with its F.
      for (size_t k = 0; k < m.dimension(); ++k) {
        const auto& b = m.bounds()[k];
        std::cout << "  " << m.names()[k] << " in " << (std::isfinite(b.lower) ? "[" : "(")
                  << b.lower << ", " << b.upper << (std::isfinite(b.upper) ? "]" : ")") << '\n';
      }
      std::cout << "Jacobian nonzeros: " << m.jacobian_pattern().nnz() << "\nnon-smooth functions:";
      if (nonsmooth.empty()) std::cout << " none";
      for (const auto& f : nonsmooth) std::cout << ' ' << f << nonsmooth_where(f);
      std::cout << '\n';
      continue;
    }
    const problems::Game game = problems::load_game(files[i], load_options(vm));
    const interval::RunSettings settings = interval::file_settings(game);
    const problems::CompiledGame cg = problems::compile(game, options);
    check_nominal_names(game, cg, vm, settings);
    check_points(game.starts, game.solutions, solvers::GameMcp(cg).component_labels());
    std::cout << (i ? "\n" : "") << "file: " << files[i] << '\n' << describe(game, cg);
  }
  return kOk;
}

}  // namespace coordkit::app
