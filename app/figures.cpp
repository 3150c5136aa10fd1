#include "figures.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "cli.hpp"
#include "command_failure.hpp"
#include "coordkit/problems/input_error.hpp"
#include "interrupt_guard.hpp"
#include "report_reader.hpp"

extern char** environ;

namespace coordkit::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// ---- the parts of a report the figures use, validated up front -------------------------------

struct Solution {
  int id = 0;
  std::string cls;
  double cost = 0;
  std::vector<int> mirrors;
  std::map<std::string, std::map<std::string, std::vector<double>>>
      states;  // agent -> state -> z_t
  std::vector<std::vector<int>> maximal;
  std::vector<std::vector<double>> hessian;  // empty when the report has none
  std::vector<double> agent_min_eigenvalues;
  double full_min_eigenvalue = 0, threshold = 0;
  std::vector<double> x;  // the decision variables in problem order (for the landscape)
  struct Violation {
    std::string name;
    int stage = 1;
    double fraction = 0, depth = 0;
  };
  std::vector<Violation> violations;  // continuous_collisions, when the report has them
  std::string behaviour;              // behaviour.kind, when the report has it
};

struct Body {
  std::string px, py;  // the position's state names (2-D only are drawn)
  double radius = 0;
};

struct Obstacle {
  std::string name, shape;
  std::vector<double> centre, size, normal;
  std::vector<std::vector<double>> vertices;
  double radius = 0, exponent = 4, lower = 0, upper = 0;
};

struct Interval {
  int start = 0, end = 0;
  bool excluded = false;
  double p = 0, fbar = 0;
};

struct Report {
  std::string name;
  int horizon = 0;
  std::vector<std::string> agents;
  std::map<std::string, double> parameters;
  std::vector<std::vector<int>> agent_variables;
  bool contiguous = true;
  std::vector<Solution> solutions;
  std::vector<Interval> intervals;
  bool has_landscape = false;
  std::string lx, ly;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  std::vector<std::vector<double>> grid;
  std::map<std::string, Body> bodies;  // problem.geometry.agents (2-D positions)
  std::vector<Obstacle> obstacles;
  std::optional<double> dt;  // the parameter dt: time in seconds
};

class Reader {
 public:
  explicit Reader(const std::string& path) : r_(path) {}
  const ReportReader& report() const { return r_; }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    r_.fail(where, what);
  }
  const json& at(const json& j, const std::string& key, const std::string& where) const {
    return r_.at(j, key, where);
  }
  template <class T>
  T get(const json& j, const std::string& key, const std::string& where) const {
    return r_.get<T>(j, key, where);
  }
  // A number that the sparse cone route leaves null (no eigenvalue computed): NaN then.
  double eigenvalue(const json& j, const std::string& key, const std::string& where) const {
    return at(j, key, where).is_null() ? std::nan("") : get<double>(j, key, where);
  }

  // Indices and stages within what the report declares, before any figure loops over them: a
  // horizon of 2e9 drew a 2e9 x 2e9 heatmap, a set [1, 2^31 - 1] a bar to nowhere.
  void check_ranges(const Report& r) const {
    const int T = r.horizon;
    if (T < 1 || T > problems::kMaxHorizon)
      fail("problem.horizon", "a horizon of " + std::to_string(T) + " is outside 1.." +
                                  std::to_string(problems::kMaxHorizon));
    if (r.contiguous && !r.intervals.empty() &&
        r.intervals.size() != static_cast<size_t>(T) * static_cast<size_t>(T + 1) / 2)
      fail("intervals", std::to_string(r.intervals.size()) +
                            " contiguous intervals, a horizon of " + std::to_string(T) + " has " +
                            std::to_string(static_cast<size_t>(T) * (T + 1) / 2));
    for (size_t k = 0; k < r.intervals.size(); ++k) {
      const Interval& I = r.intervals[k];
      if (r.contiguous && (I.start < 1 || I.start > I.end || I.end > T))
        fail("intervals[" + std::to_string(k) + "]", "[" + std::to_string(I.start) + ", " +
                                                         std::to_string(I.end) +
                                                         "] is not within 1.." + std::to_string(T));
    }
    for (size_t k = 0; k < r.solutions.size(); ++k) {
      const std::string w = "solutions[" + std::to_string(k) + "]";
      for (const auto& set : r.solutions[k].maximal)
        for (const int t : set)
          if (t < 1 || t > T)
            fail(w + ".maximal_coordinated_sets",
                 "stage " + std::to_string(t) + " is outside 1.." + std::to_string(T));
      const auto& h = r.solutions[k].hessian;
      for (const auto& row : h)
        if (row.size() != h.size()) fail(w + ".hessian", "the Hessian is not square");
      for (const int m : r.solutions[k].mirrors)
        if (m < 0 || static_cast<size_t>(m) >= r.solutions.size())
          fail(w + ".mirrors", "solution " + std::to_string(m) + " does not exist");
    }
  }

  void read_geometry(const json& g, Report& r) const {
    const std::string w = "problem.geometry";
    for (const auto& [agent, b] : at(g, "agents", w).items()) {
      const auto position = get<std::vector<std::string>>(b, "position", w + ".agents");
      if (position.size() != 2) continue;
      r.bodies[agent] = {position[0], position[1], get<double>(b, "radius", w + ".agents")};
    }
    for (const json& o : at(g, "obstacles", w)) {
      Obstacle ob;
      ob.name = get<std::string>(o, "name", w + ".obstacles");
      ob.shape = get<std::string>(o, "shape", w + ".obstacles");
      auto numbers = [&](const char* key) {
        return o.contains(key) ? get<std::vector<double>>(o, key, w + ".obstacles")
                               : std::vector<double>{};
      };
      ob.centre = numbers("centre");
      ob.size = o.contains("semi_axes") ? numbers("semi_axes") : numbers("size");
      ob.normal = numbers("normal");
      if (o.contains("vertices"))
        ob.vertices = get<std::vector<std::vector<double>>>(o, "vertices", w + ".obstacles");
      ob.radius = o.value("radius", 0.0);
      ob.exponent = o.value("exponent", 4.0);
      ob.lower = o.value("lower", 0.0);
      ob.upper = o.value("upper", 0.0);
      const bool planar = (ob.centre.empty() || ob.centre.size() == 2) &&
                          (ob.normal.empty() || ob.normal.size() == 2) &&
                          (ob.size.empty() || ob.size.size() == 2);
      if (planar) r.obstacles.push_back(std::move(ob));
    }
  }

  Report read() const {
    const json& j = r_.document();
    Report r;
    const json& p = at(j, "problem", "report");
    r.name = get<std::string>(p, "name", "problem");
    r.horizon = get<int>(p, "horizon", "problem");
    r.agents = get<std::vector<std::string>>(p, "agents", "problem");
    r.parameters = get<std::map<std::string, double>>(p, "parameters", "problem");
    r.agent_variables.resize(r.agents.size());
    const json& vars = at(p, "variables", "problem");
    for (size_t v = 0; v < vars.size(); ++v) {
      const std::string a =
          get<std::string>(vars[v], "agent", "problem.variables[" + std::to_string(v) + "]");
      const auto it = std::find(r.agents.begin(), r.agents.end(), a);
      if (it == r.agents.end()) fail("problem.variables", "unknown agent '" + a + "'");
      r.agent_variables[static_cast<size_t>(it - r.agents.begin())].push_back(static_cast<int>(v));
    }
    if (r.parameters.count("dt") && r.parameters.at("dt") > 0) r.dt = r.parameters.at("dt");
    if (p.contains("geometry")) read_geometry(at(p, "geometry", "problem"), r);
    r.contiguous = get<std::string>(at(at(j, "settings", "report"), "coordination", "settings"),
                                    "family", "settings.coordination") == "contiguous";
    const json& sols = at(j, "solutions", "report");
    if (!sols.is_array()) fail("solutions", "is not a list");
    for (size_t k = 0; k < sols.size(); ++k) {
      const std::string w = "solutions[" + std::to_string(k) + "]";
      const json& s = sols[k];
      Solution sol;
      sol.id = get<int>(s, "id", w);
      sol.cls = get<std::string>(s, "class", w);
      sol.cost = get<double>(s, "team_cost", w);
      sol.mirrors = get<std::vector<int>>(s, "mirrors", w);
      sol.states =
          get<std::map<std::string, std::map<std::string, std::vector<double>>>>(s, "states", w);
      for (const json& m : at(s, "maximal_coordinated_sets", w))
        sol.maximal.push_back(get<std::vector<int>>(m, "set", w + ".maximal_coordinated_sets"));
      const json& h = at(s, "hessian", w);
      if (!h.is_null()) sol.hessian = get<std::vector<std::vector<double>>>(s, "hessian", w);
      const json& ev = at(s, "evidence", w);
      sol.full_min_eigenvalue = eigenvalue(ev, "full_min_eigenvalue", w + ".evidence");
      sol.threshold = get<double>(ev, "threshold", w + ".evidence");
      for (const auto& a : r.agents)
        sol.agent_min_eigenvalues.push_back(
            eigenvalue(at(ev, "agent_min_eigenvalues", w), a, w + ".evidence"));
      sol.x = r_.variables(k);
      if (s.contains("continuous_collisions"))
        for (const json& e : at(s, "continuous_collisions", w))
          sol.violations.push_back({get<std::string>(e, "name", w + ".continuous_collisions"),
                                    get<int>(e, "stage", w + ".continuous_collisions"),
                                    get<double>(e, "fraction", w + ".continuous_collisions"),
                                    get<double>(e, "depth", w + ".continuous_collisions")});
      if (s.contains("behaviour"))
        sol.behaviour = get<std::string>(at(s, "behaviour", w), "kind", w + ".behaviour");
      r.solutions.push_back(std::move(sol));
    }
    for (const json& I : at(j, "intervals", "report")) {
      Interval iv;
      iv.excluded = get<bool>(I, "excluded", "intervals");
      iv.p = get<double>(I, "p", "intervals");
      if (!iv.excluded) iv.fbar = get<double>(I, "fbar", "intervals");
      if (r.contiguous) {
        iv.start = get<int>(I, "start", "intervals");
        iv.end = get<int>(I, "end", "intervals");
      }
      r.intervals.push_back(iv);
    }
    if (j.contains("landscape")) {
      const json& l = j["landscape"];
      r.has_landscape = true;
      r.lx = get<std::string>(l, "x", "landscape");
      r.ly = get<std::string>(l, "y", "landscape");
      const auto xr = get<std::vector<double>>(l, "x_range", "landscape"),
                 yr = get<std::vector<double>>(l, "y_range", "landscape");
      if (xr.size() != 2 || yr.size() != 2) fail("landscape", "ranges need two numbers");
      r.x0 = xr[0];
      r.x1 = xr[1];
      r.y0 = yr[0];
      r.y1 = yr[1];
      r.grid = get<std::vector<std::vector<double>>>(l, "team_cost", "landscape");
      const size_t pts = static_cast<size_t>(get<int>(l, "points", "landscape"));
      if (pts < 2 || r.grid.size() != pts)
        fail("landscape", "the grid does not have 'points' rows");
      for (const auto& row : r.grid)
        if (row.size() != pts) fail("landscape", "a grid row does not have 'points' values");
    }
    // Reports without problem.geometry (hand-written constraints): agents with states px and
    // py, of the parameter `radius` where there is one.
    if (r.bodies.empty() && !r.solutions.empty())
      for (const auto& [agent, states] : r.solutions.front().states)
        if (states.count("px") && states.count("py"))
          r.bodies[agent] = {"px", "py",
                             r.parameters.count("radius") ? r.parameters.at("radius") : 0.0};
    check_ranges(r);
    return r;
  }

 private:
  ReportReader r_;
};

// ---- gnuplot ---------------------------------------------------------------------------------

std::string color_of(const std::string& cls) {
  return cls == "coordinated" ? "#2ca02c" : cls == "uncoordinated" ? "#d62728" : "#7f7f7f";
}

std::string quote(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '\'')
      out += "''";
    else if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~')
      out += std::string("\\\\") + c;
    else
      out += c;
  }
  return "'" + out + "'";
}

std::string fmt(double v, int precision = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", precision, v);
  return b;
}

// Solutions to draw, cheapest first: those `--solutions` selects (default every non-rejected
// one), without mirror images of one already drawn unless asked; `left_out` says what was not.
std::vector<const Solution*> drawn(const Report& r, const PlotOptions& o, std::string* left_out) {
  std::vector<const Solution*> out, order;
  for (const auto& s : r.solutions) order.push_back(&s);
  std::stable_sort(order.begin(), order.end(),
                   [](const Solution* a, const Solution* b) { return a->cost < b->cost; });
  std::set<int> shown;
  int rejected = 0, mirrors = 0, unselected = 0;
  for (const Solution* s : order) {
    if (!o.ids.empty() && !std::count(o.ids.begin(), o.ids.end(), s->id)) {
      ++unselected;
      continue;
    }
    if (o.ids.empty() && !o.rejected && s->cls == "rejected") {
      ++rejected;
      continue;
    }
    if (!o.mirrors && std::any_of(s->mirrors.begin(), s->mirrors.end(),
                                  [&](int m) { return shown.count(m) && m != s->id; })) {
      ++mirrors;
      continue;
    }
    shown.insert(s->id);
    out.push_back(s);
  }
  // Grouped: uncoordinated first (they decide p*), then coordinated, then rejected; by cost
  // within a class.
  auto rank = [](const Solution* s) {
    return s->cls == "uncoordinated" ? 0 : s->cls == "coordinated" ? 1 : 2;
  };
  std::stable_sort(out.begin(), out.end(),
                   [&](const Solution* a, const Solution* b) { return rank(a) < rank(b); });
  if (left_out) {
    std::ostringstream os;
    if (rejected) os << rejected << " rejected (--solutions all draws them)";
    if (mirrors) os << (os.tellp() ? ", " : "") << mirrors << " mirror images (--mirrors)";
    if (unselected) os << (os.tellp() ? ", " : "") << unselected << " not in --solutions";
    *left_out = os.str();
  }
  return out;
}

// Panels per page of a multi-panel figure; more solutions make more pages (NAME, NAME_2, ...).
std::vector<std::vector<const Solution*>> pages(const std::vector<const Solution*>& sols,
                                                size_t per_page) {
  std::vector<std::vector<const Solution*>> out;
  for (size_t k = 0; k < sols.size(); k += per_page)
    out.emplace_back(sols.begin() + static_cast<long>(k),
                     sols.begin() + static_cast<long>(std::min(sols.size(), k + per_page)));
  return out;
}
std::string page_name(const std::string& base, size_t page) {
  return page == 0 ? base : base + "_" + std::to_string(page + 1);
}

void layout(size_t panels, int& cols, int& rows) {
  cols = panels <= 1 ? 1 : panels <= 4 ? 2 : 3;
  rows = static_cast<int>((panels + static_cast<size_t>(cols) - 1) / static_cast<size_t>(cols));
}

Figure landscape(const Report& r) {
  std::ostringstream os;
  const size_t pts = r.grid.size();
  os << "$grid << EOD\n";
  for (size_t i = 0; i < pts; ++i) {
    for (size_t j = 0; j < pts; ++j) {
      const double x = r.x0 + (r.x1 - r.x0) * static_cast<double>(i) / static_cast<double>(pts - 1);
      const double y = r.y0 + (r.y1 - r.y0) * static_cast<double>(j) / static_cast<double>(pts - 1);
      os << x << ' ' << y << ' ' << r.grid[j][i] << '\n';
    }
    os << '\n';
  }
  os << "EOD\n";
  for (const char* cls : {"coordinated", "uncoordinated", "rejected"}) {
    os << "$" << cls << " << EOD\n";
    for (const auto& s : r.solutions)
      if (s.cls == cls) os << s.x[0] << ' ' << s.x[1] << " 0\n";
    os << "EOD\n";
  }
  os << "set title " << quote(r.name + ": team cost") << "\nset xlabel " << quote(r.lx)
     << "\nset ylabel " << quote(r.ly)
     << "\nset view map\nset size ratio -1\nset contour base\nset cntrparam levels 18\nunset "
        "clabel\n"
        "set pm3d at b\nset palette rgb 33,13,10\nset key top left box opaque\n"
        "set xrange ["
     << r.x0 << ":" << r.x1 << "]\nset yrange [" << r.y0 << ":" << r.y1 << "]\n"
     << "splot $grid u 1:2:3 w pm3d notitle, $grid u 1:2:3 w l lc rgb 'black' nosurface notitle, "
        "$coordinated u 1:2:3 w p pt 3 ps 3 lw 2 lc rgb '#2ca02c' nocontours title 'coordinated', "
        "$uncoordinated u 1:2:3 w p pt 3 ps 3 lw 2 lc rgb '#d62728' nocontours title "
        "'uncoordinated'";
  bool any_rejected = false;
  for (const auto& s : r.solutions) any_rejected |= s.cls == "rejected";
  if (any_rejected)
    os << ", $rejected u 1:2:3 w p pt 2 ps 2 lc rgb '#7f7f7f' nocontours title 'rejected'";
  os << '\n';
  return {"landscape", 900, 800, os.str()};
}

Figure slice(const Report& r) {
  // The grid row nearest y = 0.
  const size_t pts = r.grid.size();
  size_t row = 0;
  double best = 1e300;
  for (size_t j = 0; j < pts; ++j) {
    const double y = r.y0 + (r.y1 - r.y0) * static_cast<double>(j) / static_cast<double>(pts - 1);
    if (std::abs(y) < best) {
      best = std::abs(y);
      row = j;
    }
  }
  const double y = r.y0 + (r.y1 - r.y0) * static_cast<double>(row) / static_cast<double>(pts - 1);
  std::ostringstream os;
  os << "$slice << EOD\n";
  for (size_t i = 0; i < pts; ++i)
    os << r.x0 + (r.x1 - r.x0) * static_cast<double>(i) / static_cast<double>(pts - 1) << ' '
       << r.grid[row][i] << '\n';
  os << "EOD\n$on << EOD\n";
  for (const auto& s : r.solutions)
    if (std::abs(s.x[1] - y) < 1e-6) os << s.x[0] << ' ' << s.cost << ' ' << '"' << s.cls << "\"\n";
  os << "EOD\n";
  os << "set title " << quote(r.name + ": slice at " + r.ly + " = " + fmt(y, 3)) << "\nset xlabel "
     << quote(r.lx) << "\nset ylabel 'team cost'\nset grid\nset key top center\n"
     << "plot $slice u 1:2 w l lw 2 lc rgb '#1f77b4' title 'team cost', "
        "$on u 1:2 w p pt 7 ps 2 lc rgb '#d62728' title 'solutions on the slice'\n";
  return {"slice", 900, 500, os.str()};
}

Figure hessians(const Report& r, const std::vector<const Solution*>& sols) {
  std::ostringstream os;
  std::vector<const Solution*> with;
  for (const Solution* s : sols)
    if (!s->hessian.empty()) with.push_back(s);
  if (with.size() > 9) with.resize(9);
  int cols, rows;
  layout(with.size(), cols, rows);
  os << "set multiplot layout " << rows << "," << cols << " title "
     << quote(r.name + ": Hessian at each solution") << "\n";
  os << "set palette defined (-1 '#2166ac', 0 'white', 1 '#b2182b')\nunset key\nset size ratio "
        "-1\nset xtics 1\nset ytics 1\n";
  for (const Solution* s : with) {
    const size_t n = s->hessian.size();
    double m = 1e-12;
    for (const auto& row : s->hessian)
      for (double v : row) m = std::max(m, std::abs(v));
    os << "$H" << s->id << " << EOD\n";
    for (const auto& row : s->hessian) {
      for (double v : row) os << v << ' ';
      os << '\n';
    }
    os << "EOD\n";
    // Without eigenvalues (sparse cone route) the verdicts come from the class.
    bool blocks = s->cls != "rejected";
    std::string agents;
    for (size_t a = 0; a < s->agent_min_eigenvalues.size(); ++a) {
      if (!std::isnan(s->agent_min_eigenvalues[a]))
        blocks = blocks && s->agent_min_eigenvalues[a] > s->threshold;
      agents += (a ? ", " : "") + fmt(s->agent_min_eigenvalues[a], 3);
    }
    const bool full = std::isnan(s->full_min_eigenvalue) ? s->cls == "coordinated"
                                                         : s->full_min_eigenvalue > s->threshold;
    os << "set title "
       << quote("#" + std::to_string(s->id) + " " + s->cls + ": full H " +
                (full ? "PD" : "not PD") + " (min eig " + fmt(s->full_min_eigenvalue, 3) +
                "), blocks " + (blocks ? "PD" : "not PD") + " (" + agents + ")")
       << " font ',9'\nset cbrange [" << -m << ":" << m << "]\nset xrange [-0.5:" << n - 0.5
       << "]\nset yrange [" << n - 0.5 << ":-0.5]\n";
    // Agent blocks outlined.
    os << "unset object\n";
    size_t at = 0;
    for (const auto& vars : r.agent_variables) {
      os << "set object rect from " << at - 0.5 << "," << at - 0.5 << " to "
         << at + vars.size() - 0.5 << "," << at + vars.size() - 0.5
         << " fs empty border lc rgb 'black' lw 2 front\n";
      at += vars.size();
    }
    os << "plot $H" << s->id << " matrix w image";
    if (n <= 6) os << ", $H" << s->id << " matrix u 1:2:(sprintf('%.3f', $3)) w labels font ',9'";
    os << '\n';
  }
  os << "unset multiplot\n";
  return {"hessians", 1200, 900, os.str()};
}

// The first state of each agent over stages 1..T+1 (in seconds where the problem has dt), with
// the maximal coordinated sets as green bars: a set of control stages [s, e] moves the states
// from stage s to e + 1. Up to 12 panels a page.
Figure trajectories(const Report& r, const std::vector<const Solution*>& shown,
                    const std::string& name, const std::string& note) {
  std::ostringstream os;
  int cols, rows;
  layout(shown.size(), cols, rows);
  const double dt = r.dt.value_or(1.0);
  auto time = [&](double stage) { return r.dt ? (stage - 1) * dt : stage; };
  os << "set multiplot layout " << rows << "," << cols << " title "
     << quote(r.name + ": trajectories and coordination intervals" + note) << "\n";
  os << "set grid\nset xlabel " << (r.dt ? "'time (s)'" : "'t'")
     << "\nset key outside right top vertical font ',8'\nset xrange [" << time(1) << ":"
     << time(r.horizon + 1) << "]\n";
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#9467bd", "#8c564b"};
  for (const Solution* s : shown) {
    double lo = 1e300, hi = -1e300;
    std::string plot;
    size_t k = 0;
    for (const auto& agent : r.agents) {
      const auto it = s->states.find(agent);
      if (it == s->states.end() || it->second.empty()) continue;
      const auto& [state, z] = *it->second.begin();
      os << "$z" << s->id << "_" << k << " << EOD\n";
      for (size_t t = 0; t < z.size(); ++t) {
        os << time(static_cast<double>(t) + 1) << ' ' << z[t] << '\n';
        lo = std::min(lo, z[t]);
        hi = std::max(hi, z[t]);
      }
      os << "EOD\n";
      plot += std::string(plot.empty() ? "" : ", ") + "$z" + std::to_string(s->id) + "_" +
              std::to_string(k) + " u 1:2 w lp pt 7 ps 0.6 lw 2 lc rgb '" + colors[k % 4] +
              "' title " + quote(agent + "." + state);
      ++k;
    }
    if (plot.empty()) continue;
    const double span = std::max(hi - lo, 1e-6), bar = 0.06 * span;
    const double bottom = lo - bar * (1.5 * static_cast<double>(s->maximal.size()) + 1);
    os << "unset object\nset yrange [" << bottom << ":" << hi + 0.1 * span << "]\n";
    for (size_t b = 0; b < s->maximal.size(); ++b) {
      const double y0 = lo - bar * (1.5 * static_cast<double>(b) + 1.5);
      os << "set object rect from " << time(s->maximal[b].front()) << "," << y0 << " to "
         << time(s->maximal[b].back() + 1) << "," << y0 + bar
         << " fc rgb '#2ca02c' fs solid 0.8 noborder\n";
    }
    os << "set title "
       << quote("#" + std::to_string(s->id) + " " + s->cls + ", cost " + fmt(s->cost))
       << " font ',10' tc rgb '" << color_of(s->cls) << "'\nset ylabel 'z_t'\nplot " << plot
       << '\n';
  }
  os << "unset multiplot\n";
  return {name, 1400, 900, os.str()};
}

// p* (or fbar) of every contiguous interval on a grid of its first stage (x) against its length
// (y): readable at any T. Intervals outside the coordination problem (SOL_S empty) are grey, a
// p* of zero is white; values are written in the cells up to T = 12.
}  // namespace

Figure interval_heatmap(const std::string& file_name, const std::string& title, int T,
                        const std::vector<HeatCell>& cells, bool probability) {
  std::ostringstream os;
  os << "$m << EOD\n";
  std::ostringstream labels, absent;
  for (const auto& I : cells) {
    const bool defined = !I.excluded;
    const double v = I.value;
    if (defined)
      os << I.start << ' ' << I.end - I.start + 1 << ' ' << fmt(v, 8) << '\n';
    else
      absent << I.start << ' ' << I.end - I.start + 1 << '\n';
    if (defined && T <= 12 && (!probability || v > 0))
      labels << I.start << ' ' << I.end - I.start + 1 << " \"" << fmt(v, probability ? 3 : 2)
             << "\"\n";
  }
  os << "EOD\n$labels << EOD\n"
     << labels.str() << "EOD\n$absent << EOD\n"
     << absent.str() << "EOD\n";
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& I : cells)
    if (!I.excluded) lo = std::min(lo, I.value), hi = std::max(hi, I.value);
  if (!probability && hi - lo <= 1e-12 * (1 + std::abs(hi)))  // one value: a range around it
    os << "set cbrange [" << lo - 0.5 - 0.01 * std::abs(lo) << ":" << hi + 0.5 + 0.01 * std::abs(hi)
       << "]\n";
  os << "set title " << quote(title)
     << "\nset xlabel 'first stage s of S = [s, s + length - 1]'\nset ylabel 'length of S'"
     << "\nset xrange [0.5:" << T + 0.5 << "]\nset yrange [0.5:" << T + 0.5 << "]\n"
     << (T <= 24 ? "set xtics 1\nset ytics 1\n" : "") << "set size ratio -1\nunset key\n"
     << "set label 1 'grey: not in the coordination problem (no solution is coordinated on "
        "S); blank: no such interval' at screen 0.02, screen 0.02 font ',8'\n"
     << (probability ? "set palette defined (0 'white', 1 '#fdae6b', 2 '#e6550d', 3 "
                       "'#7f2704')\nset cbrange [0:*]\n"
                     : "set palette defined (0 '#2ca02c', 1 'white', 2 '#d62728')\n")
     << "plot "
     << (absent.tellp() ? "$absent u 1:2:(0.5):(0.5) w boxxyerror fs solid 1.0 noborder lc rgb "
                          "'#bdbdbd', "
                        : "")
     << "$m u 1:2:(0.5):(0.5):3 w boxxyerror fs solid 1.0 noborder lc palette";
  if (T <= 12) os << ", $labels u 1:2:3 w labels font '," << (T > 8 ? 7 : 9) << "'";
  os << '\n';
  return {file_name, 900, 800, os.str()};
}

namespace {

Figure heatmap(const Report& r, bool probability) {
  std::vector<HeatCell> cells;
  for (const auto& I : r.intervals)
    cells.push_back({I.start, I.end, I.excluded, probability ? I.p : I.fbar});
  return interval_heatmap(
      probability ? "p_heatmap" : "fbar_heatmap",
      r.name + (probability ? ": optimal coordination distribution p*"
                            : ": mean cost fbar(S) of the solutions coordinated on S"),
      r.horizon, cells, probability);
}

// The outline of an obstacle as gnuplot objects (and, for half-planes and lanes, their lines
// across the window [x0, x1] x [y0, y1]).
std::string obstacle_objects(const Obstacle& o, double x0, double x1, double y0, double y1) {
  std::ostringstream os;
  const std::string style = " fc rgb '#525252' fs transparent solid 0.35 border lc rgb '#252525'";
  auto polygon = [&](const std::vector<std::vector<double>>& v) {
    os << "set object polygon from " << v[0][0] << "," << v[0][1];
    for (size_t k = 1; k < v.size(); ++k) os << " to " << v[k][0] << "," << v[k][1];
    os << " to " << v[0][0] << "," << v[0][1] << style << " front\n";
  };
  if (o.shape == "circle") {
    os << "set object circle at " << o.centre[0] << "," << o.centre[1] << " size " << o.radius
       << style << " front\n";
  } else if (o.shape == "box") {
    const double w = o.size[0] / 2, h = o.size[1] / 2, x = o.centre[0], y = o.centre[1];
    polygon({{x - w, y - h}, {x + w, y - h}, {x + w, y + h}, {x - w, y + h}});
  } else if (o.shape == "polygon") {
    polygon(o.vertices);
  } else if (o.shape == "superellipse") {
    std::vector<std::vector<double>> v;
    for (int k = 0; k < 96; ++k) {
      const double th = 2 * M_PI * k / 96, c = std::cos(th), sn = std::sin(th);
      v.push_back(
          {o.centre[0] + o.size[0] * std::copysign(std::pow(std::abs(c), 2 / o.exponent), c),
           o.centre[1] + o.size[1] * std::copysign(std::pow(std::abs(sn), 2 / o.exponent), sn)});
    }
    polygon(v);
  } else {  // half_plane, lane: the boundary lines n . p = value
    const double nx = o.normal[0], ny = o.normal[1];
    std::vector<double> values{o.upper};
    if (o.shape == "lane") values.push_back(o.lower);
    for (double b : values) {
      if (std::abs(ny) > std::abs(nx))
        os << "set arrow from " << x0 << "," << (b - nx * x0) / ny << " to " << x1 << ","
           << (b - nx * x1) / ny << " nohead lw 3 lc rgb '#252525' front\n";
      else
        os << "set arrow from " << (b - ny * y0) / nx << "," << y0 << " to " << (b - ny * y1) / nx
           << "," << y1 << " nohead lw 3 lc rgb '#252525' front\n";
    }
  }
  return os.str();
}

// The window of a robots figure around every path and obstacle, and whether equal axes fit it
// (a 110 m x 4 m road drawn to scale is a line).
struct Window {
  double x0, x1, y0, y1;
  bool to_scale;
};
Window window_of(const Report& r, const std::vector<const Solution*>& sols) {
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300, margin = 0.1;
  for (const Solution* s : sols)
    for (const auto& [agent, body] : r.bodies) {
      const auto it = s->states.find(agent);
      if (it == s->states.end() || !it->second.count(body.px) || !it->second.count(body.py))
        continue;
      for (double v : it->second.at(body.px)) xlo = std::min(xlo, v), xhi = std::max(xhi, v);
      for (double v : it->second.at(body.py)) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
      margin = std::max(margin, body.radius + 0.1);
    }
  for (const auto& o : r.obstacles)
    if (o.shape == "circle" || o.shape == "box" || o.shape == "superellipse") {
      const double hx = o.shape == "circle" ? o.radius
                        : o.shape == "box"  ? o.size[0] / 2
                                            : o.size[0];
      const double hy = o.shape == "circle" ? o.radius
                        : o.shape == "box"  ? o.size[1] / 2
                                            : o.size[1];
      xlo = std::min(xlo, o.centre[0] - hx), xhi = std::max(xhi, o.centre[0] + hx);
      ylo = std::min(ylo, o.centre[1] - hy), yhi = std::max(yhi, o.centre[1] + hy);
    } else if (o.shape == "polygon") {
      for (const auto& v : o.vertices)
        xlo = std::min(xlo, v[0]), xhi = std::max(xhi, v[0]), ylo = std::min(ylo, v[1]),
        yhi = std::max(yhi, v[1]);
    }
  const double w = xhi - xlo + 2 * margin, h = yhi - ylo + 2 * margin;
  const bool to_scale = std::max(w, h) <= 4 * std::min(w, h);
  Window win{xlo - margin, xhi + margin, ylo - margin, yhi + margin, to_scale};
  if (to_scale) {  // square around the centre
    const double half = 0.5 * std::max(w, h), cx = 0.5 * (xlo + xhi), cy = 0.5 * (ylo + yhi);
    win = {cx - half, cx + half, cy - half, cy + half, true};
  }
  return win;
}

// One panel of robots: every agent's path with its body at each sample (discs of its radius),
// start and end marks, the obstacles, and a red cross where two bodies (or a body and an
// obstacle) overlap between samples. `upto`: draw stages 1..upto only (animation frames).
std::string robot_panel(const Report& r, const Solution& s, const Window& win, size_t upto) {
  std::ostringstream os, plot;
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#17becf", "#bcbd22"};
  size_t k = 0;
  std::map<std::string, std::pair<const std::vector<double>*, const std::vector<double>*>> paths;
  for (const auto& agent : r.agents) {
    const auto b = r.bodies.find(agent);
    const auto it = s.states.find(agent);
    if (b == r.bodies.end() || it == s.states.end() || !it->second.count(b->second.px) ||
        !it->second.count(b->second.py))
      continue;
    const auto& px = it->second.at(b->second.px);
    const auto& py = it->second.at(b->second.py);
    paths[agent] = {&px, &py};
    const size_t n = std::min({px.size(), py.size(), upto});
    const std::string d = "$p" + std::to_string(s.id) + "_" + std::to_string(k);
    os << d << " << EOD\n";
    for (size_t t = 0; t < n; ++t) os << px[t] << ' ' << py[t] << ' ' << b->second.radius << '\n';
    os << "EOD\n";
    const std::string c = colors[k % 6];
    auto add = [&](const std::string& x) { plot << (plot.tellp() ? ", " : "") << x; };
    if (b->second.radius > 0)
      add(d + " u 1:2:3 w circles lc rgb '" + c + "' fs transparent solid 0.08 noborder notitle");
    add(d + " u 1:2 w lp pt 7 ps 0.5 lw 2 lc rgb '" + c + "' title " + quote(agent));
    add(d + " every ::0::0 u 1:2 w p pt 9 ps 1.6 lc rgb '" + c + "' notitle");
    if (n == px.size())
      add(d + " every ::" + std::to_string(n - 1) + " u 1:2 w p pt 5 ps 1.6 lc rgb '" + c +
          "' notitle");
    ++k;
  }
  // Violations between samples: the midpoint of the two bodies (or the body) at the deepest point.
  std::ostringstream marks;
  for (const auto& v : s.violations) {
    if (static_cast<size_t>(v.stage) + 1 > upto) continue;
    std::vector<std::string> parts;
    std::stringstream ss(v.name);
    for (std::string x; std::getline(ss, x, '/');) parts.push_back(x);
    double x = 0, y = 0;
    int count = 0;
    for (size_t q = 1; q < parts.size(); ++q)
      if (paths.count(parts[q])) {
        const auto& [px, py] = paths[parts[q]];
        const size_t t = static_cast<size_t>(v.stage) - 1;
        x += (*px)[t] + v.fraction * ((*px)[t + 1] - (*px)[t]);
        y += (*py)[t] + v.fraction * ((*py)[t + 1] - (*py)[t]);
        ++count;
      }
    if (count) marks << x / count << ' ' << y / count << '\n';
  }
  if (marks.tellp()) {
    os << "$x" << s.id << " << EOD\n" << marks.str() << "EOD\n";
    plot << ", $x" << s.id << " u 1:2 w p pt 2 ps 2 lw 3 lc rgb '#d62728' title 'overlap'";
  }
  os << "unset object\nunset arrow\n";
  for (const auto& o : r.obstacles) os << obstacle_objects(o, win.x0, win.x1, win.y0, win.y1);
  std::string title = "#" + std::to_string(s.id) + " " + s.cls + ", cost " + fmt(s.cost);
  if (!s.violations.empty())
    title += ", " + std::to_string(s.violations.size()) + " overlaps between samples";
  os << "set title " << quote(title) << " font ',9' tc rgb '" << color_of(s.cls) << "'\n";
  if (!plot.tellp()) return os.str();
  os << "plot " << plot.str() << '\n';
  return os.str();
}

std::string robot_axes(const Window& win) {
  std::ostringstream os;
  os << "set grid\n"
     << (win.to_scale ? "set size ratio -1\n" : "set size noratio\n")
     << "set key outside right top vertical samplen 1.5 spacing 0.9 font ',7'\n"
     << "set tics font ',8'\nset xlabel 'x'\nset ylabel 'y'\n"
     << "set xrange [" << win.x0 << ":" << win.x1 << "]\nset yrange [" << win.y0 << ":" << win.y1
     << "]\n";
  return os.str();
}

// Robots in the plane (agents with 2-D positions in problem.geometry), six panels a page.
Figure robots(const Report& r, const std::vector<const Solution*>& page, const Window& win,
              const std::string& name, const std::string& note) {
  std::ostringstream os;
  int cols, rows;
  layout(page.size(), cols, rows);
  os << "set multiplot layout " << rows << "," << cols << " title "
     << quote(r.name + ": paths in the plane" + (win.to_scale ? "" : " (axes not to scale)") +
              note +
              " | triangle: start, square: end, discs: bodies at the samples, grey: "
              "obstacles, red x: bodies overlapping between samples")
     << " font ',10'\n"
     << robot_axes(win);
  for (const Solution* s : page) os << robot_panel(r, *s, win, std::string::npos);
  os << "unset multiplot\n";
  return {name, 1650, 1050, os.str()};
}

// An animated GIF of one solution: the paths growing stage by stage.
Figure animation(const Report& r, const Solution& s) {
  const Window win = window_of(r, {&s});
  std::ostringstream os;
  os << robot_axes(win);
  for (int t = 1; t <= r.horizon + 1; ++t) {
    os << robot_panel(r, s, win, static_cast<size_t>(t));
    if (r.dt)
      os << "set label 99 " << quote("t = " + fmt((t - 1) * *r.dt, 2) + " s")
         << " at graph 0.02, graph 0.95\n";
  }
  Figure f{"robots_" + std::to_string(s.id), 800, 700, os.str()};
  f.animated = true;
  return f;
}

bool has_robots(const Report& r) { return !r.bodies.empty(); }

struct Interrupted {};  // a signal arrived while a figure rendered

std::vector<std::string> extensions(const Figure& f) {
  if (f.animated) return {".gif", ".gp"};
  return {".png", ".svg", ".gp"};
}

int run_gnuplot(const std::string& gnuplot, const fs::path& script, const fs::path& cwd) {
  const std::string script_s = script.string();
  std::vector<char*> argv{const_cast<char*>(gnuplot.c_str()), const_cast<char*>(script_s.c_str()),
                          nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid;
  const int rc = posix_spawnp(&pid, gnuplot.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  InterruptGuard::set_child(pid);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  InterruptGuard::set_child(0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

std::string find_on_path(const std::string& program) {
  if (program.find('/') != std::string::npos)
    return access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');) {
    const fs::path candidate = fs::path(d.empty() ? "." : d) / program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

std::vector<std::string> plot_report(const std::string& report_path, const std::string& dir,
                                     const PlotOptions& o) {
  const Reader reader(report_path);
  const Report r = reader.read();
  const std::string gnuplot = find_on_path(o.gnuplot);
  if (gnuplot.empty())
    throw CommandFailure(
        "gnuplot not found on PATH: install the Debian package gnuplot-nox (apt-get install "
        "gnuplot-nox)");
  std::string left_out;
  const auto sols = drawn(r, o, &left_out);
  const std::string note = left_out.empty() ? "" : " (not drawn: " + left_out + ")";
  std::vector<Figure> figures;
  if (r.has_landscape) {
    figures.push_back(landscape(r));
    figures.push_back(slice(r));
  }
  if (std::any_of(sols.begin(), sols.end(),
                  [](const Solution* s) { return !s->hessian.empty(); }) &&
      r.has_landscape)
    figures.push_back(hessians(r, sols));
  if (r.horizon > 1 && !sols.empty()) {
    const auto p = pages(sols, 12);
    for (size_t k = 0; k < p.size(); ++k)
      figures.push_back(trajectories(r, p[k], page_name("trajectories", k), note));
  }
  const bool any_member = std::any_of(r.intervals.begin(), r.intervals.end(),
                                      [](const Interval& I) { return !I.excluded; });
  if (r.contiguous && any_member && r.horizon > 1) {
    figures.push_back(heatmap(r, true));
    figures.push_back(heatmap(r, false));
  }
  if (has_robots(r) && !sols.empty()) {
    const Window win = window_of(r, sols);
    const auto p = pages(sols, 6);
    for (size_t k = 0; k < p.size(); ++k)
      figures.push_back(robots(r, p[k], win, page_name("robots", k), note));
  }
  for (const int id : o.animate) {
    const auto it = std::find_if(r.solutions.begin(), r.solutions.end(),
                                 [&](const Solution& s) { return s.id == id; });
    if (it == r.solutions.end())
      throw UsageError("--animate " + std::to_string(id) + ": the report has no solution " +
                       std::to_string(id));
    if (!has_robots(r))
      throw UsageError("--animate: the report has no agents with 2-D positions to animate");
    figures.push_back(animation(r, *it));
  }
  for (Figure& f : beyond_figures(reader.report())) figures.push_back(std::move(f));
  if (!left_out.empty()) std::cerr << "note: not drawn: " << left_out << '\n';

  return render_figures(figures, dir, gnuplot);
}

std::string gnuplot_text(std::string s) { return quote(std::move(s)); }

std::vector<std::string> render_figures(const std::vector<Figure>& figures, const std::string& dir,
                                        const std::string& gnuplot) {
  ensure_directory(dir);
  // Killed midway (Ctrl-C, kill, a closed terminal), plot stops gnuplot, removes its temporary
  // directory and ends by the same signal: no half-written figures, no gnuplot left running.
  const InterruptGuard guard;
  std::error_code ec;
  const fs::path tmp = fs::absolute(fs::path(dir) / (".coordkit-plot-" + std::to_string(getpid())));
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  std::vector<std::string> outputs;
  try {
    for (const Figure& f : figures) {
      std::ofstream gp(tmp / (f.name + ".gp"));
      if (f.animated)
        gp << "set terminal gif animate delay 20 loop 0 size " << f.width << "," << f.height
           << "\nset output '" << f.name << ".gif'\n"
           << f.body << "\nunset output\n";
      for (const char* term : {"png", "svg"}) {
        if (f.animated) break;
        gp << (std::string(term) == "png" ? "set terminal pngcairo enhanced font 'Sans,10' size "
                                          : "set terminal svg enhanced font 'Sans,10' size ")
           << f.width << "," << f.height << "\nset output '" << f.name << "." << term
           << "'\nreset session\n"
           << f.body << "\nunset output\n";
      }
      gp.close();
      const int rc = run_gnuplot(gnuplot, tmp / (f.name + ".gp"), tmp);
      if (InterruptGuard::interrupted()) throw Interrupted{};
      if (rc != 0)
        throw CommandFailure("gnuplot failed on " + f.name + ".gp (exit code " +
                             std::to_string(rc) + ")");
      for (const std::string& ext : extensions(f))
        if (ext != ".gp" &&
            (!fs::exists(tmp / (f.name + ext)) || fs::file_size(tmp / (f.name + ext)) == 0))
          throw CommandFailure("gnuplot wrote no " + f.name + ext);
    }
    for (const Figure& f : figures)
      for (const std::string& ext : extensions(f)) {
        fs::rename(tmp / (f.name + ext), fs::path(dir) / (f.name + ext));
        outputs.push_back((fs::path(dir) / (f.name + ext)).string());
      }
  } catch (...) {
    fs::remove_all(tmp, ec);
    if (InterruptGuard::interrupted()) InterruptGuard::reraise();
    throw;
  }
  fs::remove_all(tmp, ec);
  if (InterruptGuard::interrupted()) InterruptGuard::reraise();
  return outputs;
}

}  // namespace coordkit::app
