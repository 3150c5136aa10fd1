// The figures of the report's sections beyond the paper (figures.hpp: beyond_figures): the price
// of communication, the cost of miscoordination, p* of the partially coordinated games per
// coalition, and the coalitions' mass.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "figures.hpp"
#include "report_reader.hpp"

namespace coordkit::app {

using json = nlohmann::json;

namespace {

std::string set_label(const json& s) {
  std::ostringstream os;
  if (s.contains("coalition")) {
    const auto& c = s.at("coalition");
    for (size_t k = 0; k < c.size(); ++k) os << (k ? "+" : "") << c.at(k).get<std::string>();
    os << ' ';
  }
  if (s.contains("start")) {
    os << '[' << s.at("start").get<int>() << ", " << s.at("end").get<int>() << ']';
  } else {
    os << '{';
    const auto st = s.at("stages").get<std::vector<int>>();
    for (size_t k = 0; k < st.size(); ++k) os << (k ? "," : "") << st[k];
    os << '}';
  }
  return os.str();
}

// p* of the sets that get the most mass at some scale (at most 8), and the share of the
// attainable saving, against the scale of c; a line where coordinating stops paying.
Figure price_figure(const std::string& file_name, const std::string& title, const json& price) {
  const auto scales = price.at("scales").get<std::vector<double>>();
  const auto share = price.at("share").get<std::vector<double>>();
  const auto& sets = price.at("sets");
  std::vector<std::pair<double, size_t>> peak;
  for (size_t k = 0; k < sets.size(); ++k) {
    const auto p = sets.at(k).at("p").get<std::vector<double>>();
    peak.emplace_back(*std::max_element(p.begin(), p.end()), k);
  }
  std::stable_sort(peak.begin(), peak.end(), [](auto& a, auto& b) { return a.first > b.first; });
  peak.resize(std::min<size_t>(8, peak.size()));
  std::ostringstream os;
  os << "$p << EOD\n";
  for (size_t s = 0; s < scales.size(); ++s) {
    os << scales[s];
    for (const auto& [top, k] : peak) os << ' ' << sets.at(k).at("p").at(s).get<double>();
    os << ' ' << share.at(s) << '\n';
  }
  os << "EOD\n";
  const double threshold = price.at("threshold").get<double>();
  os << "set multiplot layout 2,1 title " << gnuplot_text(title) << "\nset logscale x\nset grid\n"
     << "set format x '10^{%L}'\nset key outside right\nset ylabel 'p*_S'\n"
     << "set xlabel 'scale of the communication cost c'\n";
  const bool pays = price.at("stops_paying_at").is_number();
  const double stop = pays ? price.at("stops_paying_at").get<double>() : 0.0;
  if (pays)
    os << "set arrow 1 from " << stop << ", graph 0 to " << stop
       << ", graph 1 nohead dt 2 lc rgb '#555555'\n";
  os << "plot ";
  for (size_t j = 0; j < peak.size(); ++j)
    os << (j ? ", " : "") << "$p u 1:" << j + 2 << " w l lw 2 title "
       << gnuplot_text(set_label(sets.at(peak[j].second)));
  os << "\nset ylabel 'share of the attainable saving'\nset yrange [0:1.05]\n"
     << "plot $p u 1:" << peak.size() + 2
     << " w l lw 2 lc rgb '#1f77b4' title 'saving / attainable', " << threshold
     << " w l dt 3 lc rgb '#d62728' title "
     << gnuplot_text(std::to_string(static_cast<int>(std::lround(100 * threshold))) + " %") << '\n'
     << "unset multiplot\n";
  return {file_name, 1000, 800, os.str()};
}

// The team cost of each mixed profile in which the first agent executes solution i (rows) and
// every other agent solution j (columns); the diagonal is the solution itself. Violating
// profiles are marked. At most the 30 solutions with the most weight.
Figure miscoordination_figure(const json& r) {
  const json& m = r.at("miscoordination");
  const std::string first = r.at("problem").at("agents").at(0).get<std::string>();
  auto ids = m.at("solutions").get<std::vector<int>>();
  const auto w = m.at("weights").get<std::vector<double>>();
  std::vector<size_t> order(ids.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return w.at(a) > w.at(b); });
  order.resize(std::min<size_t>(30, order.size()));
  std::map<int, size_t> index;  // solution id -> row and column
  for (size_t k = 0; k < order.size(); ++k) index[ids[order[k]]] = k;
  std::map<int, double> own;
  for (const json& s : r.at("solutions"))
    own[s.at("id").get<int>()] = s.at("team_cost").get<double>();
  std::ostringstream cells, marks;
  for (const auto& [id, k] : index) cells << k << ' ' << k << ' ' << own[id] << '\n';
  for (const json& p : m.at("one_agent_out_of_step")) {
    if (p.at("agent") != first) continue;
    const auto i = index.find(p.at("executes").get<int>()),
               j = index.find(p.at("others_execute").get<int>());
    if (i == index.end() || j == index.end()) continue;
    cells << i->second << ' ' << j->second << ' ' << p.at("team_cost").get<double>() << '\n';
    if (p.at("max_violation").get<double>() > m.at("tolerance").get<double>())
      marks << i->second << ' ' << j->second << '\n';
  }
  std::ostringstream tics;
  for (const auto& [id, k] : index) tics << (tics.tellp() ? ", " : "") << '"' << id << "\" " << k;
  std::ostringstream os;
  char head[256];
  std::snprintf(head, sizeof head,
                ": mixed profiles (expected %.4g independent, %.4g agreed; %.0f %% violate)",
                m.at("expected_cost").get<double>(), m.at("agreed_cost").get<double>(),
                100 * m.at("violation_probability").get<double>());
  os << "$m << EOD\n"
     << cells.str() << "EOD\n$x << EOD\n"
     << marks.str() << "EOD\n"
     << "set title " << gnuplot_text(r.at("problem").at("name").get<std::string>() + head)
     << "\nset xlabel " << gnuplot_text("the solution the others execute") << "\nset ylabel "
     << gnuplot_text("the solution " + first + " executes") << "\nset xtics (" << tics.str()
     << ") rotate by 90 font ',7'\nset ytics (" << tics.str()
     << ") font ',7'\nset size ratio -1\nset palette defined (0 '#2ca02c', 1 'white', 2 "
        "'#d62728')\nset cblabel 'team cost'\nunset key\n"
     << "set xrange [-0.5:" << order.size() - 0.5 << "]\nset yrange [-0.5:" << order.size() - 0.5
     << "]\nplot $m u 2:1:(0.5):(0.5):3 w boxxyerror fs solid 1.0 noborder lc palette"
     << (marks.tellp() ? ", $x u 2:1 w p pt 2 ps 0.8 lc rgb 'black' title 'violates a constraint'"
                       : "")
     << '\n';
  return {"miscoordination", 900, 850, os.str()};
}

std::vector<Figure> figures_of(const json& r);

}  // namespace

std::vector<Figure> beyond_figures(const ReportReader& reader) {
  // The schema checked the sections' fields; what it cannot (lists of unequal length, a set
  // without its stages) is a malformed report, not a crash.
  try {
    return figures_of(reader.document());
  } catch (const nlohmann::json::exception& e) {
    reader.fail("report", std::string("a section beyond the paper cannot be drawn: ") + e.what());
  } catch (const std::out_of_range& e) {
    reader.fail("report", "a section beyond the paper has lists of unequal length");
  }
}

namespace {

std::vector<Figure> figures_of(const json& r) {
  std::vector<Figure> out;
  const std::string name = r.at("problem").at("name").get<std::string>();
  const int T = r.at("problem").at("horizon").get<int>();
  if (r.contains("price_of_communication"))
    out.push_back(price_figure("price_of_communication", name + ": the price of communication",
                               r.at("price_of_communication")));
  if (r.contains("miscoordination")) out.push_back(miscoordination_figure(r));
  if (!r.contains("coordinated_equilibria")) return out;
  const json& e = r.at("coordinated_equilibria");
  if (e.at("price_of_communication").is_object())
    out.push_back(price_figure("coordinated_price_of_communication",
                               name + ": the price of communication (coordinated equilibria)",
                               e.at("price_of_communication")));
  const bool contiguous = r.at("settings").at("coordination").at("family") == "contiguous";
  // One p* heatmap per coalition, its sets in the family's order (contiguous, T > 1).
  std::vector<std::string> order;
  std::map<std::string, std::vector<HeatCell>> cells;
  for (const json& s : e.at("sets")) {
    std::string c;
    for (const auto& a : s.at("coalition")) c += (c.empty() ? "" : "+") + a.get<std::string>();
    if (!cells.count(c)) order.push_back(c);
    if (contiguous)
      cells[c].push_back({s.at("start").get<int>(), s.at("end").get<int>(),
                          s.at("excluded").get<bool>(), s.at("p").get<double>()});
  }
  const bool team = order.size() == 1;
  for (const auto& c : order) {
    if (!contiguous || T < 2) break;
    out.push_back(interval_heatmap(
        team ? "coordinated_p_heatmap" : "coalition_" + c + "_p_heatmap",
        name + ": p* when " + (team ? "the team" : c) + " chooses the controls of S jointly", T,
        cells[c], true));
  }
  if (team || !r.contains("coalitions")) return out;
  std::ostringstream os;
  os << "$m << EOD\n";
  for (const json& c : r.at("coalitions")) {
    std::string n;
    for (const auto& a : c.at("agents")) n += (n.empty() ? "" : "+") + a.get<std::string>();
    os << '"' << n << "\" " << c.at("p").get<double>() << ' ' << c.at("q").get<double>() << '\n';
  }
  os << "EOD\nset title " << gnuplot_text(name + ": mass of each coalition in p* and in q")
     << "\nset style data histograms\nset style histogram clustered gap 1\n"
        "set style fill solid 0.8 border -1\nset ylabel 'probability'\nset yrange [0:*]\n"
        "set grid ytics\nset key top right\n"
        "plot $m u 2:xtic(1) title 'p*' lc rgb '#e6550d', '' u 3 title 'q (nominal)' lc rgb "
        "'#9ecae1'\n";
  out.push_back({"coalitions_p", 900, 500, os.str()});
  return out;
}

}  // namespace

}  // namespace coordkit::app
