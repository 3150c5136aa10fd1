// The coordkit Python module (_coordkit): games loaded from files or text, their values and
// derivatives as numpy / scipy.sparse, the analysis with its results as numpy arrays and its
// report as the CLI writes it, and the MCP solver from one start. The Python package
// (app/python/coordkit) wraps it; docstrings there and here are the API's documentation.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <optional>
#include <thread>

#include "cli.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/problem_file.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"
#include "report.hpp"
#include "solve_report.hpp"
#include "verify_report.hpp"

namespace py = pybind11;
namespace cp = coordkit::problems;
namespace ci = coordkit::interval;
namespace cs = coordkit::solvers;

namespace {

// A game as loaded, compiled once.
struct PyGame {
  cp::Game game;
  cp::CompiledGame compiled;
  std::string file;
  explicit PyGame(cp::Game g)
      : game(std::move(g)), compiled(cp::compile(game)), file(game.source_file) {}
};

cp::LoadOptions load_options(const py::dict& params, std::optional<int> horizon) {
  cp::LoadOptions o;
  o.horizon = horizon;
  for (const auto& [k, v] : params)
    o.parameters.emplace_back(py::str(k), py::str(v));  // numbers and expressions alike
  return o;
}

py::array_t<double> vector(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

// scipy.sparse's (data, (row, col)) triple of a row pattern's values; `mirror`: the pattern is
// a lower triangle of a symmetric matrix, add its upper half.
py::tuple triplets(const cp::SparsePattern& p, const std::vector<double>& values, bool mirror) {
  std::vector<double> data;
  std::vector<int> rows, cols;
  for (int r = 0; r < p.rows; ++r)
    for (int k = p.row_start[static_cast<size_t>(r)]; k < p.row_start[static_cast<size_t>(r) + 1];
         ++k) {
      const int c = p.col[static_cast<size_t>(k)];
      data.push_back(values[static_cast<size_t>(k)]);
      rows.push_back(r);
      cols.push_back(c);
      if (mirror && r != c) {
        data.push_back(values[static_cast<size_t>(k)]);
        rows.push_back(c);
        cols.push_back(r);
      }
    }
  auto ints = [](const std::vector<int>& v) {
    return py::array_t<int>(static_cast<py::ssize_t>(v.size()), v.data());
  };
  return py::make_tuple(vector(data), py::make_tuple(ints(rows), ints(cols)),
                        py::make_tuple(p.rows, p.cols));
}

py::dict eval_game(const PyGame& g, const std::vector<double>& x,
                   std::optional<std::vector<double>> y) {
  const auto& cg = g.compiled;
  if (x.size() != cg.num_variables())
    throw py::value_error("expected " + std::to_string(cg.num_variables()) +
                          " decision variables, got " + std::to_string(x.size()));
  std::vector<double> m = y.value_or(std::vector<double>(cg.num_constraints(), 0.0));
  if (m.size() != cg.num_constraints())
    throw py::value_error("expected " + std::to_string(cg.num_constraints()) +
                          " multipliers, got " + std::to_string(m.size()));
  auto ws = cg.make_workspace();
  std::vector<double> f(cg.num_objectives()), c(cg.num_constraints());
  cg.evaluate(x, f, c, ws);
  std::vector<double> grad(cg.gradient_pattern().nnz()), jac(cg.jacobian_pattern().nnz());
  cg.first_derivatives(x, grad, jac, ws);
  py::list hessians;
  for (size_t a = 0; a < cg.num_agents(); ++a) {
    std::vector<double> h(cg.hessian_pattern().nnz());
    cg.lagrangian_hessian(static_cast<int>(a), x, m, h, ws);
    hessians.append(triplets(cg.hessian_pattern(), h, true));
  }
  std::vector<double> states(cg.states().size());
  cg.state_trajectory(x, states, ws);
  py::dict out;
  out["objectives"] = vector(f);
  out["gradients"] = triplets(cg.gradient_pattern(), grad, false);
  out["constraints"] = vector(c);
  out["jacobian"] = triplets(cg.jacobian_pattern(), jac, false);
  out["hessians"] = hessians;
  out["states"] = vector(states);
  return out;
}

// Keyword settings over `s`, by the one table of settings (interval/settings.hpp).
void apply_settings(const py::dict& settings, ci::RunSettings& s) {
  for (const auto& [k, v] : settings) {
    const std::string key = py::str(k);
    const ci::SettingSpec* spec = ci::find_setting(key);
    if (!spec)
      throw py::value_error("unknown setting '" + key +
                            "' (see docs/problem-format.md, Analysis settings)");
    std::string text = py::isinstance<py::bool_>(v) ? (v.cast<bool>() ? "true" : "false")
                                                    : std::string(py::str(v));
    std::optional<double> number;
    if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) number = v.cast<double>();
    std::string error;
    const auto value = ci::parse_setting(*spec, text, number, error);
    if (!value) throw py::value_error(error);
    spec->set(s, *value);
  }
}

// Runs `work` on its own thread with the GIL released, checking for Ctrl-C every 50 ms; on a
// signal sets `cancel` (the multistart then skips its remaining starts), waits and rethrows.
template <class T>
T interruptible(std::atomic<bool>& cancel, const std::function<T()>& work) {
  std::packaged_task<T()> task(work);
  std::future<T> result = task.get_future();
  std::thread runner(std::move(task));
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    while (result.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        cancel = true;
        interrupted = true;
        PyErr_Clear();
      }
    }
  }
  runner.join();
  if (interrupted) {
    PyErr_SetString(PyExc_KeyboardInterrupt, "the analysis was interrupted");
    throw py::error_already_set();
  }
  return result.get();
}

// Any problem file as its MCP (coordkit solve): a kind: mcp file as written, a game file as its
// KKT system with shared multipliers.
struct PyMcp {
  cs::ProblemFile problem;
};

py::array_t<double> vector(const Eigen::VectorXd& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

Eigen::VectorXd point(const std::vector<double>& z, const cs::Mcp& mcp) {
  if (z.size() != static_cast<size_t>(mcp.dimension()))
    throw py::value_error("expected a point of " + std::to_string(mcp.dimension()) +
                          " components, got " + std::to_string(z.size()));
  return Eigen::Map<const Eigen::VectorXd>(z.data(), static_cast<long>(z.size()));
}

// F(z) and the Jacobian as scipy.sparse's (data, (row, col), shape).
py::dict eval_mcp(const PyMcp& p, const std::vector<double>& values) {
  const cs::Mcp& mcp = *p.problem.mcp;
  const Eigen::VectorXd z = point(values, mcp);
  Eigen::VectorXd F(mcp.dimension());
  mcp.evaluate(z, F);
  Eigen::SparseMatrix<double> J = mcp.jacobian_pattern();
  mcp.jacobian(z, J);
  std::vector<double> data;
  std::vector<int> rows, cols;
  for (int c = 0; c < J.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(J, c); it; ++it) {
      data.push_back(it.value());
      rows.push_back(static_cast<int>(it.row()));
      cols.push_back(c);
    }
  auto ints = [](const std::vector<int>& v) {
    return py::array_t<int>(static_cast<py::ssize_t>(v.size()), v.data());
  };
  Eigen::VectorXd residual(mcp.dimension());
  cs::natural_residual(z, F, mcp.lower(), mcp.upper(), residual);
  py::dict out;
  out["F"] = vector(F);
  out["jacobian"] = py::make_tuple(vector(data), py::make_tuple(ints(rows), ints(cols)),
                                   py::make_tuple(mcp.dimension(), mcp.dimension()));
  out["natural_residual"] = residual.size() ? residual.lpNorm<Eigen::Infinity>() : 0.0;
  return out;
}

py::dict solve_result(const cs::SemismoothNewtonResult& r) {
  py::dict out;
  out["status"] = cs::to_string(r.status);
  out["message"] = r.message;
  out["z"] = vector(r.z);
  out["natural_residual"] = r.natural_residual;
  out["iterations"] = r.total_iterations;
  out["attempts"] = r.attempts;
  return out;
}

struct PyAnalysis {
  std::shared_ptr<PyGame> game;
  ci::Analysis analysis;
};

py::dict analysis_arrays(const PyAnalysis& a) {
  const auto& cg = a.game->compiled;
  const auto& sols = a.analysis.multistart.solutions;
  const size_t n = cg.num_variables(), m = cg.num_constraints();
  py::array_t<double> x({sols.size(), n}), y({sols.size(), m});
  auto xs = x.mutable_unchecked<2>();
  auto ys = y.mutable_unchecked<2>();
  std::vector<double> costs, hits;
  py::list classes;
  for (size_t k = 0; k < sols.size(); ++k) {
    for (size_t v = 0; v < n; ++v) xs(k, v) = sols[k].z(static_cast<long>(v));
    for (size_t j = 0; j < m; ++j) ys(k, j) = sols[k].z(static_cast<long>(n + j));
    costs.push_back(sols[k].team_cost);
    hits.push_back(sols[k].hits);
    classes.append(coordkit::classify::to_string(a.analysis.classified[k].verdict.solution_class));
  }
  std::vector<double> p, fbar, q;
  py::list intervals;
  for (const auto& I : a.analysis.intervals) {
    intervals.append(py::cast(I.stages));
    p.push_back(I.p);
    q.push_back(I.q);
    fbar.push_back(I.excluded ? std::nan("") : I.fbar);
  }
  py::dict out;
  out["solutions"] = x;
  out["multipliers"] = y;
  out["costs"] = vector(costs);
  out["hits"] = vector(hits);
  out["classes"] = classes;
  out["intervals"] = intervals;
  out["p"] = vector(p);
  out["q"] = vector(q);
  out["fbar"] = vector(fbar);
  return out;
}

}  // namespace

PYBIND11_MODULE(_coordkit, m) {
  m.doc() = "coordkit: when should a team of agents coordinate? (the compiled core)";
  // coordkit.InputError (a ValueError) with the file, line, column and message of the error.
  static py::exception<cp::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cp::InputError& e) {
      py::object instance = py::handle(input_error.ptr())(e.what());
      instance.attr("file") = e.file();
      instance.attr("line") = e.line();
      instance.attr("column") = e.column();
      instance.attr("message") = e.message();
      PyErr_SetObject(input_error.ptr(), instance.ptr());
    } catch (const coordkit::app::UsageError& e) {  // a bad start or setting
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<PyGame, std::shared_ptr<PyGame>>(m, "Game")
      .def_property_readonly("name", [](const PyGame& g) { return g.compiled.name(); })
      .def_property_readonly("horizon", [](const PyGame& g) { return g.compiled.horizon(); })
      .def_property_readonly("file", [](const PyGame& g) { return g.file; })
      .def_property_readonly("agents", [](const PyGame& g) { return g.compiled.agents(); })
      .def_property_readonly("parameters",
                             [](const PyGame& g) {
                               py::dict d;
                               for (const auto& [k, v] : g.compiled.parameters()) d[py::str(k)] = v;
                               return d;
                             })
      .def_property_readonly("variables",
                             [](const PyGame& g) {
                               std::vector<std::string> out;
                               for (const auto& v : g.compiled.variables()) out.push_back(v.label);
                               return out;
                             })
      .def_property_readonly("constraints",
                             [](const PyGame& g) {
                               std::vector<std::string> out;
                               for (const auto& c : g.compiled.constraints())
                                 out.push_back(c.label);
                               return out;
                             })
      .def_property_readonly("states",
                             [](const PyGame& g) {
                               std::vector<std::string> out;
                               for (const auto& s : g.compiled.states()) out.push_back(s.label);
                               return out;
                             })
      .def("_eval", &eval_game, py::arg("x"), py::arg("multipliers") = py::none())
      .def("_analyze",
           [](const std::shared_ptr<PyGame>& g, const py::dict& settings) {
             ci::RunSettings s = ci::file_settings(g->game);
             apply_settings(settings, s);
             if (const std::string e = s.analysis.validate(g->compiled.horizon()); !e.empty())
               throw py::value_error("settings: " + e);
             std::atomic<bool> cancel{false};
             s.analysis.multistart.cancel = &cancel;
             auto a = std::make_shared<PyAnalysis>();
             a->game = g;
             a->analysis = interruptible<ci::Analysis>(
                 cancel, [&] { return ci::run_analysis(g->compiled, s.analysis); });
             a->analysis.settings.multistart.cancel = nullptr;
             return a;
           })
      .def("_solve", [](const std::shared_ptr<PyGame>& g, const std::vector<double>& z0) {
        const cs::GameMcp mcp(g->compiled);
        if (z0.size() != static_cast<size_t>(mcp.dimension()))
          throw py::value_error("expected a start of " + std::to_string(mcp.dimension()) +
                                " components (variables, then multipliers)");
        cs::SemismoothNewtonResult r;
        {
          py::gil_scoped_release release;
          r = cs::solve_with_restarts(
              mcp, Eigen::Map<const Eigen::VectorXd>(z0.data(), static_cast<long>(z0.size())), {});
        }
        return solve_result(r);
      });

  py::class_<PyMcp, std::shared_ptr<PyMcp>>(m, "Mcp")
      .def_property_readonly("name", [](const PyMcp& p) { return p.problem.name; })
      .def_property_readonly("file", [](const PyMcp& p) { return p.problem.file; })
      .def_property_readonly("is_game", [](const PyMcp& p) { return p.problem.game != nullptr; })
      .def_property_readonly("labels", [](const PyMcp& p) { return p.problem.labels; })
      .def_property_readonly("lower", [](const PyMcp& p) { return vector(p.problem.mcp->lower()); })
      .def_property_readonly("upper", [](const PyMcp& p) { return vector(p.problem.mcp->upper()); })
      .def_property_readonly("starts",
                             [](const PyMcp& p) {
                               py::dict out;
                               for (const auto& start : p.problem.starts)
                                 out[py::str(start.name)] =
                                     vector(cs::point_over(start, p.problem, 0.0));
                               return out;
                             })
      .def("_eval", &eval_mcp)
      .def("_solve",
           [](const PyMcp& p, const std::vector<double>& z0) {
             const Eigen::VectorXd z = point(z0, *p.problem.mcp);
             cs::SemismoothNewtonResult r;
             {
               py::gil_scoped_release release;
               r = cs::solve_with_restarts(*p.problem.mcp, z, {});
             }
             return solve_result(r);
           })
      .def("_search", [](const std::shared_ptr<PyMcp>& p, const py::dict& settings,
                         const std::string& start, bool explicit_start) {
        ci::RunSettings s = coordkit::app::solve_settings(p->problem);
        apply_settings(settings, s);
        std::atomic<bool> cancel{false};
        s.analysis.multistart.cancel = &cancel;
        const auto run = interruptible<coordkit::app::SolveRun>(cancel, [&] {
          return coordkit::app::solve_problem(p->problem, s, start, explicit_start);
        });
        return py::make_tuple(run.report.dump(), coordkit::app::solve_table(p->problem, run),
                              run.all_ok);
      });

  py::class_<PyAnalysis, std::shared_ptr<PyAnalysis>>(m, "Analysis")
      .def("_arrays", &analysis_arrays)
      .def("_report_json",
           [](const PyAnalysis& a) {
             auto r = coordkit::app::make_report(a.game->compiled, a.game->file, a.analysis);
             r["problem"]["horizon_overridden"] = a.game->game.horizon_overridden;
             return r.dump();
           })
      .def("_summary", [](const PyAnalysis& a) {
        return coordkit::app::summary_table(a.game->compiled, a.analysis);
      });

  m.def("_load", [](const std::string& path, const py::dict& params, std::optional<int> horizon) {
    return std::make_shared<PyGame>(cp::load_game(path, load_options(params, horizon)));
  });
  m.def("_load_mcp", [](const std::string& path) {
    auto p = std::make_shared<PyMcp>();
    p->problem = cs::load_problem_file(path);
    return p;
  });
  m.def("_verify",
        [](const std::string& report, const std::string& problem, double tol, double cost_tol) {
          coordkit::app::Verification v;
          {
            py::gil_scoped_release release;
            v = coordkit::app::verify_report(report, problem, tol, cost_tol);
          }
          py::list solutions;
          for (const auto& s : v.solutions) {
            py::dict d;
            d["stored_cost"] = s.stored_cost;
            d["cost_difference"] = s.cost_difference;
            d["stationarity"] = s.stationarity;
            d["feasibility"] = s.feasibility;
            d["complementarity"] = s.complementarity;
            d["stored_class"] = s.stored_class;
            d["recomputed_class"] = s.recomputed_class;
            d["failures"] = s.failures;
            solutions.append(d);
          }
          return py::make_tuple(solutions, v.failures, coordkit::app::verification_table(v));
        });
  m.def("_kind", [](const std::string& path) { return cp::problem_kind(path); });
  m.def("_loads", [](const std::string& text, const py::dict& params, std::optional<int> horizon) {
    return std::make_shared<PyGame>(
        cp::load_game_from_string(text, "<string>", load_options(params, horizon)));
  });
}
