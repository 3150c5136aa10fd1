// coordkit eval FILE --at POINT.json: values and exact derivatives at a point, as JSON.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "command_failure.hpp"
#include "coordkit/problems/loader.hpp"
#include "point_file.hpp"

namespace coordkit::app {

namespace {

using json = nlohmann::ordered_json;

json sparse_entries(const problems::SparsePattern& p, const std::vector<double>& values,
                    const std::vector<std::string>& row_names,
                    const std::vector<std::string>& col_names) {
  json entries = json::array();
  for (int r = 0; r < p.rows; ++r)
    for (int k = p.row_start[static_cast<size_t>(r)]; k < p.row_start[static_cast<size_t>(r) + 1];
         ++k)
      if (values[static_cast<size_t>(k)] != 0.0)
        entries.push_back({row_names[static_cast<size_t>(r)],
                           col_names[static_cast<size_t>(p.col[static_cast<size_t>(k)])],
                           values[static_cast<size_t>(k)]});
  return entries;
}

json evaluate(const problems::CompiledGame& cg, const Point& p) {
  auto ws = cg.make_workspace();
  std::vector<double> f(cg.num_objectives()), c(cg.num_constraints());
  cg.evaluate(p.x, f, c, ws);
  std::vector<double> grad(cg.gradient_pattern().nnz()), jac(cg.jacobian_pattern().nnz());
  cg.first_derivatives(p.x, grad, jac, ws);
  std::vector<std::string> var_names, con_names, obj_names;
  for (const auto& v : cg.variables()) var_names.push_back(v.label);
  for (const auto& k : cg.constraints()) con_names.push_back(k.label);
  for (size_t k = 0; k < cg.num_objectives(); ++k)
    obj_names.push_back(cg.is_team_game() ? "team" : cg.agents()[k]);

  json out;
  out["schema"] = "coordkit.eval/1";
  out["formulation"] = to_string(cg.formulation());
  json objectives = json::array();
  for (size_t k = 0; k < f.size(); ++k) {
    json g = json::object();
    const auto& gp = cg.gradient_pattern();
    for (int e = gp.row_start[k]; e < gp.row_start[k + 1]; ++e)
      g[var_names[static_cast<size_t>(gp.col[static_cast<size_t>(e)])]] =
          grad[static_cast<size_t>(e)];
    objectives.push_back({{"name", obj_names[k]}, {"value", f[k]}, {"gradient", g}});
  }
  out["objectives"] = objectives;
  json constraints = json::array();
  for (size_t j = 0; j < c.size(); ++j) {
    const auto& info = cg.constraints()[j];
    const bool ineq = info.kind == problems::ConstraintKind::Inequality;
    constraints.push_back(
        {{"name", info.label},
         {"kind", to_string(info.kind)},
         {"owner", info.shared() ? "shared" : cg.agents()[static_cast<size_t>(info.owner)]},
         {"origin", to_string(info.origin)},
         {"value", c[j]},
         {"violation", ineq ? std::max(0.0, -c[j]) : std::fabs(c[j])}});
  }
  out["constraints"] = constraints;
  out["jacobian"] = {{"structural_nonzeros", cg.jacobian_pattern().nnz()},
                     {"entries", sparse_entries(cg.jacobian_pattern(), jac, con_names, var_names)}};
  json hessians = json::array();
  std::vector<double> h(cg.hessian_pattern().nnz());
  for (size_t i = 0; i < cg.num_agents(); ++i) {
    cg.lagrangian_hessian(static_cast<int>(i), p.x, p.multipliers, h, ws);
    const json entries = sparse_entries(cg.hessian_pattern(), h, var_names, var_names);
    hessians.push_back({{"agent", cg.agents()[i]},
                        {"structural_nonzeros", cg.hessian_pattern().nnz()},
                        {"nonzeros", entries.size()},
                        {"lower_triangle", entries}});
  }
  out["lagrangian_hessians"] = hessians;
  std::vector<double> z(cg.states().size());
  cg.state_trajectory(p.x, z, ws);
  json states = json::object();
  for (size_t s = 0; s < z.size(); ++s) states[cg.states()[s].label] = z[s];
  out["states"] = states;
  return out;
}

// A `kind: mcp` file at a point: per variable its bounds, F and natural residual, and the
// Jacobian's nonzero entries (row: the F of a variable, column: a variable).
json evaluate(const problems::CompiledMcpModel& m, const Point& p) {
  auto ws = m.make_workspace();
  std::vector<double> F(m.dimension()), jac(m.jacobian_pattern().nnz());
  m.evaluate(p.x, F, ws);
  m.jacobian(p.x, jac, ws);
  json out;
  out["schema"] = "coordkit.eval-mcp/1";
  json vars = json::array();
  double worst = 0;
  for (size_t i = 0; i < m.dimension(); ++i) {
    const auto& b = m.bounds()[i];
    const double r = std::fabs(p.x[i] - std::clamp(p.x[i] - F[i], b.lower, b.upper));
    worst = std::isnan(r) ? r : std::max(worst, r);
    vars.push_back({{"name", m.names()[i]},
                    {"value", p.x[i]},
                    // Infinite bounds as words: a non-finite value is what eval flags.
                    {"lower", std::isfinite(b.lower) ? json(b.lower) : json("-inf")},
                    {"upper", std::isfinite(b.upper) ? json(b.upper) : json("inf")},
                    {"F", F[i]},
                    {"natural_residual", r}});
  }
  out["variables"] = vars;
  out["natural_residual"] = worst;
  std::vector<std::string> rows;
  for (const auto& n : m.names()) rows.push_back("F of " + n);
  out["jacobian"] = {{"structural_nonzeros", m.jacobian_pattern().nnz()},
                     {"entries", sparse_entries(m.jacobian_pattern(), jac, rows, m.names())}};
  return out;
}

// JSON has no NaN or infinity (nlohmann writes them as null, which reads as "no value"): each is
// written as the string "nan", "inf" or "-inf" instead, and counted; `first` names the first.
int mark_non_finite(json& j, const std::string& path, std::string& first) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (std::isfinite(v)) return 0;
    j = std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
    if (first.empty()) first = path + " = " + j.get<std::string>();
    return 1;
  }
  int count = 0;
  if (j.is_object())
    for (auto& [key, value] : j.items()) count += mark_non_finite(value, path + "." + key, first);
  if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i)
      count += mark_non_finite(j[i], path + "[" + std::to_string(i) + "]", first);
  return count;
}

}  // namespace

int run_eval(const std::vector<std::string>& args) {
  po::options_description d("coordkit eval options");
  d.add_options()("file", po::value<std::string>()->required(), "problem file")(
      "at", po::value<std::string>()->required(),
      "POINT.json: {\"variables\": {\"a.u[1]\": 0.5, ...}, \"multipliers\": {...}}")(
      "out,o", po::value<std::string>()->default_value("-"), "output file (default: stdout)");
  add_compile_options(d);
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "file",
          "usage: coordkit eval FILE --at POINT.json [--out FILE]\n"
          "Prints objectives with gradients, constraint values and Jacobian,\n"
          "each agent's Lagrangian Hessian (nonzero entries) and the states, as JSON;\n"
          "for a kind: mcp file each variable's bounds, F and natural residual and F's Jacobian.",
          vm))
    return kOk;
  const std::string file = vm["file"].as<std::string>();
  json out;
  if (problems::problem_kind(file) == "mcp") {
    const problems::CompiledMcpModel m = problems::compile(problems::load_mcp(file));
    out = evaluate(m, read_point(vm["at"].as<std::string>(), m.names(), {}));
  } else {
    const problems::CompiledGame cg =
        problems::compile(problems::load_game(file, load_options(vm)), compile_options(vm));
    out = evaluate(cg, read_point(vm["at"].as<std::string>(), cg));
  }
  out["problem"] = vm["file"].as<std::string>();
  std::string first;
  const int non_finite = mark_non_finite(out, "", first);
  write_json(vm["out"].as<std::string>(), out);
  if (non_finite)
    throw CommandFailure(std::to_string(non_finite) +
                         (non_finite == 1 ? " value is" : " values are") +
                         " not finite at this point (written as \"nan\", \"inf\" "
                         "or \"-inf\"; the first: " +
                         first.substr(1) + ")");
  return kOk;
}

}  // namespace coordkit::app
