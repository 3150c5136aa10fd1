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
#include <map>
#include <nlohmann/json.hpp>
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
};

class Reader {
 public:
  explicit Reader(const std::string& path) : r_(path) {}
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
    check_ranges(r);
    return r;
  }

 private:
  ReportReader r_;
};

// ---- gnuplot ---------------------------------------------------------------------------------

struct Figure {
  std::string name;
  int width, height;
  std::string body;  // gnuplot commands after the terminal is set
};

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

// Solutions to draw: rejected ones and mirror images (of a lower id) only when asked.
std::vector<const Solution*> drawn(const Report& r, const PlotOptions& o) {
  std::vector<const Solution*> out;
  std::vector<const Solution*> order;
  for (const auto& s : r.solutions) order.push_back(&s);
  std::stable_sort(order.begin(), order.end(),
                   [](const Solution* a, const Solution* b) { return a->cost < b->cost; });
  std::set<int> shown;
  for (const Solution* s : order) {
    if (!o.rejected && s->cls == "rejected") continue;
    if (!o.mirrors && std::any_of(s->mirrors.begin(), s->mirrors.end(),
                                  [&](int m) { return shown.count(m) && m != s->id; }))
      continue;
    shown.insert(s->id);
    out.push_back(s);
  }
  return out;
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

// The first state of each agent over stages 1..T+1, with the maximal coordinated sets as green
// bars: a set of control stages [s, e] moves the states from stage s to e + 1.
Figure trajectories(const Report& r, const std::vector<const Solution*>& sols) {
  std::ostringstream os;
  std::vector<const Solution*> shown = sols;
  if (shown.size() > 12) shown.resize(12);
  int cols, rows;
  layout(shown.size(), cols, rows);
  os << "set multiplot layout " << rows << "," << cols << " title "
     << quote(r.name + ": trajectories and coordination intervals") << "\n";
  os << "set grid\nset xlabel 't'\nset key bottom left font ',8'\nset xrange [1:" << r.horizon + 1
     << "]\n";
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
        os << t + 1 << ' ' << z[t] << '\n';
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
      os << "set object rect from " << s->maximal[b].front() << "," << y0 << " to "
         << s->maximal[b].back() + 1 << "," << y0 + bar
         << " fc rgb '#2ca02c' fs solid 0.8 noborder\n";
    }
    os << "set title "
       << quote("#" + std::to_string(s->id) + " " + s->cls + ", cost " + fmt(s->cost))
       << " font ',10' tc rgb '" << color_of(s->cls) << "'\nset ylabel 'z_t'\nplot " << plot
       << '\n';
  }
  os << "unset multiplot\n";
  return {"trajectories", 1200, 900, os.str()};
}

Figure heatmap(const Report& r, bool probability) {
  std::ostringstream os;
  // A full T x T grid for `with image`: NaN where start > end or the value is undefined.
  const int T = r.horizon;
  std::map<std::pair<int, int>, const Interval*> at;
  for (const auto& I : r.intervals) at[{I.start, I.end}] = &I;
  os << "$m << EOD\n";
  std::ostringstream labels;
  for (int s = 1; s <= T; ++s)
    for (int e = 1; e <= T; ++e) {
      const auto it = at.find({s, e});
      const bool defined = it != at.end() && (probability || !it->second->excluded);
      const double v = defined ? (probability ? it->second->p : it->second->fbar) : 0.0;
      os << s << ' ' << e << ' ' << (defined ? fmt(v, 6) : std::string("NaN")) << '\n';
      if (defined && (!probability || v > 0))
        labels << s << ' ' << e << " \"" << fmt(v, probability ? 3 : 2) << "\"\n";
    }
  os << "EOD\n$labels << EOD\n" << labels.str() << "EOD\n";
  os << "set title "
     << quote(r.name + (probability ? ": optimal coordination distribution p*"
                                    : ": mean cost fbar(S) of the solutions coordinated on S"))
     << "\nset xlabel 'interval end'\nset ylabel 'interval start'\nset xrange [0.5:" << T + 0.5
     << "]\nset yrange [" << T + 0.5
     << ":0.5]\nset xtics 1\nset ytics 1\nset size ratio -1\nunset key\n"
     << (probability ? "set palette defined (0 'white', 1 '#fdae6b', 2 '#e6550d', 3 "
                       "'#7f2704')\nset cbrange [0:*]\n"
                     : "set palette defined (0 '#2ca02c', 1 'white', 2 '#d62728')\n")
     << "plot $m u 2:1:3 w image, $labels u 2:1:3 w labels font '," << (T > 8 ? 7 : 9) << "'\n";
  return {probability ? "p_heatmap" : "fbar_heatmap", 900, 800, os.str()};
}

// Robots in the plane: agents with states px and py. Circles of the parameter `radius`.
Figure robots(const Report& r, const std::vector<const Solution*>& sols) {
  std::ostringstream os;
  std::vector<const Solution*> shown = sols;
  if (shown.size() > 6) shown.resize(6);
  int cols, rows;
  layout(shown.size(), cols, rows);
  const double radius = r.parameters.count("radius") ? r.parameters.at("radius") : 0.0;
  os << "set multiplot layout " << rows << "," << cols << " title "
     << quote(r.name + ": paths in the plane") << "\n";
  // One square window for every panel, around all paths.
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (const Solution* s : shown)
    for (const auto& [agent, states] : s->states) {
      if (!states.count("px") || !states.count("py")) continue;
      for (double v : states.at("px")) xlo = std::min(xlo, v), xhi = std::max(xhi, v);
      for (double v : states.at("py")) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
    }
  const double half = 0.5 * std::max(xhi - xlo, yhi - ylo) + radius + 0.1;
  const double cx = 0.5 * (xlo + xhi), cy = 0.5 * (ylo + yhi);
  os << "set grid\nset size ratio -1\nset key top right font ',8'\nset xlabel 'x'\nset ylabel 'y'\n"
     << "set xrange [" << cx - half << ":" << cx + half << "]\nset yrange [" << cy - half << ":"
     << cy + half << "]\n";
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#9467bd", "#8c564b"};
  for (const Solution* s : shown) {
    std::string plot;
    size_t k = 0;
    for (const auto& agent : r.agents) {
      const auto it = s->states.find(agent);
      if (it == s->states.end() || !it->second.count("px") || !it->second.count("py")) continue;
      const auto& px = it->second.at("px");
      const auto& py = it->second.at("py");
      const std::string d = "$p" + std::to_string(s->id) + "_" + std::to_string(k);
      os << d << " << EOD\n";
      for (size_t t = 0; t < std::min(px.size(), py.size()); ++t)
        os << px[t] << ' ' << py[t] << ' ' << radius << '\n';
      os << "EOD\n";
      const std::string c = colors[k % 4];
      if (radius > 0)
        plot += std::string(plot.empty() ? "" : ", ") + d + " u 1:2:3 w circles lc rgb '" + c +
                "' fs transparent solid 0.08 noborder notitle";
      plot += std::string(plot.empty() ? "" : ", ") + d + " u 1:2 w lp pt 7 ps 0.5 lw 2 lc rgb '" +
              c + "' title " + quote(agent) + ", " + d +
              " every ::0::0 u 1:2 w p pt 9 ps 2 lc rgb '" + c + "' " +
              (k ? "notitle" : "title 'start'") + ", " + d +
              " every ::" + std::to_string(px.size() - 1) + " u 1:2 w p pt 5 ps 2 lc rgb '" + c +
              "' " + (k ? "notitle" : "title 'end'");
      ++k;
    }
    if (plot.empty()) continue;
    os << "set title "
       << quote("#" + std::to_string(s->id) + " " + s->cls + ", cost " + fmt(s->cost))
       << " font ',10'\nplot " << plot << '\n';
  }
  os << "unset multiplot\n";
  return {"robots", 1200, 800, os.str()};
}

bool has_robots(const Report& r) {
  for (const auto& s : r.solutions)
    for (const auto& [agent, states] : s.states)
      if (states.count("px") && states.count("py")) return true;
  return false;
}

struct Interrupted {};  // a signal arrived while a figure rendered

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
  const Report r = Reader(report_path).read();
  const std::string gnuplot = find_on_path(o.gnuplot);
  if (gnuplot.empty())
    throw CommandFailure(
        "gnuplot not found on PATH: install the Debian package gnuplot-nox (apt-get install "
        "gnuplot-nox)");
  const auto sols = drawn(r, o);
  std::vector<Figure> figures;
  if (r.has_landscape) {
    figures.push_back(landscape(r));
    figures.push_back(slice(r));
  }
  if (std::any_of(sols.begin(), sols.end(),
                  [](const Solution* s) { return !s->hessian.empty(); }) &&
      r.has_landscape)
    figures.push_back(hessians(r, sols));
  if (r.horizon > 1 && !sols.empty()) figures.push_back(trajectories(r, sols));
  const bool any_member = std::any_of(r.intervals.begin(), r.intervals.end(),
                                      [](const Interval& I) { return !I.excluded; });
  if (r.contiguous && any_member && r.horizon > 1) {
    figures.push_back(heatmap(r, true));
    figures.push_back(heatmap(r, false));
  }
  // Paths in the plane show every solution: which side to pass is the question there, and the
  // critical-cone classification of constrained games is still to come.
  if (has_robots(r)) {
    PlotOptions all = o;
    all.rejected = true;
    const auto paths = drawn(r, all);
    if (!paths.empty()) figures.push_back(robots(r, paths));
  }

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
      for (const char* term : {"png", "svg"}) {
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
      for (const char* ext : {".png", ".svg"})
        if (!fs::exists(tmp / (f.name + ext)) || fs::file_size(tmp / (f.name + ext)) == 0)
          throw CommandFailure("gnuplot wrote no " + f.name + ext);
    }
    for (const Figure& f : figures)
      for (const char* ext : {".png", ".svg", ".gp"}) {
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
