// coordkit regress REPORT.json EXPECTED.json [--update]: compare a fresh analysis with the
// expected outcome stored beside a problem file (costs and classes of the distinct solutions, p*
// on the leading intervals, a residual bound and an iteration ceiling), or rewrite it on purpose.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <tuple>

#include "cli.hpp"
#include "command_failure.hpp"
#include "report_reader.hpp"

namespace coordkit::app {

namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr int kLeadingIntervals = 5;

struct Outcome {
  std::vector<std::pair<std::string, double>> solutions;     // (class, cost), sorted
  std::vector<int> hits;                                     // of each, in the same order
  std::vector<std::pair<std::vector<int>, double>> leading;  // intervals with the most mass
  std::vector<std::pair<std::vector<int>, double>> all;      // every interval, by mass
  double worst_residual = 0;
  int most_iterations = 0;
};

Outcome outcome_of(const ReportReader& r) {
  Outcome o;
  const json& doc = r.document();
  std::vector<std::tuple<std::string, double, int>> found;
  for (const json& s : r.at(doc, "solutions", "report")) {
    found.emplace_back(r.get<std::string>(s, "class", "solutions"),
                       r.get<double>(s, "team_cost", "solutions"),
                       r.get<int>(s, "hits", "solutions"));
    const json& solve = r.at(s, "solve", "solutions");
    o.worst_residual =
        std::max(o.worst_residual, r.get<double>(solve, "natural_residual", "solutions.solve"));
    o.most_iterations =
        std::max(o.most_iterations, r.get<int>(solve, "iterations", "solutions.solve"));
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return std::get<1>(a) < std::get<1>(b) ||
           (std::get<1>(a) == std::get<1>(b) && std::get<0>(a) < std::get<0>(b));
  });
  for (const auto& [cls, cost, hits] : found) {
    o.solutions.emplace_back(cls, cost);
    o.hits.push_back(hits);
  }
  std::vector<std::pair<std::vector<int>, double>> all;
  for (const json& I : r.at(doc, "intervals", "report")) {
    std::vector<int> stages;
    if (I.contains("stages")) {
      stages = r.get<std::vector<int>>(I, "stages", "intervals");
    } else {
      for (int t = r.get<int>(I, "start", "intervals"); t <= r.get<int>(I, "end", "intervals"); ++t)
        stages.push_back(t);
    }
    all.emplace_back(stages, r.get<double>(I, "p", "intervals"));
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  for (size_t k = 0; k < all.size() && static_cast<int>(k) < kLeadingIntervals && all[k].second > 0;
       ++k)
    o.leading.push_back(all[k]);
  o.all = std::move(all);
  return o;
}

std::string stages_text(const std::vector<int>& s) {
  std::string t = "{";
  for (size_t k = 0; k < s.size(); ++k) t += (k ? "," : "") + std::to_string(s[k]);
  return t + "}";
}

}  // namespace

int run_regress(const std::vector<std::string>& args) {
  po::options_description d("coordkit regress options");
  d.add_options()("report", po::value<std::string>()->required(),
                  "report.json of a fresh analysis")(
      "expected", po::value<std::string>()->required(),
      "the expected outcome (e.g. data/paper/dynamic_T6.expected.json)")(
      "update", "write the expected outcome from the report (and print what changed)");
  po::positional_options_description pos;
  pos.add("report", 1).add("expected", 1);
  po::variables_map vm;
  if (!parse_command_line(
          args, d, pos,
          "usage: coordkit regress REPORT.json EXPECTED.json [--update]\n"
          "Compares the distinct solutions (class and cost), p* on the leading intervals,\n"
          "the worst natural residual and the most iterations with the expected outcome\n"
          "(a file marked sampled: only the solutions found at least robust_hits times).\n"
          "Exit code 3 on any difference beyond the stored tolerances.",
          vm))
    return kOk;
  const ReportReader report(vm["report"].as<std::string>());
  const Outcome now = outcome_of(report);
  const std::string expected_path = vm["expected"].as<std::string>();
  std::vector<std::string> problems;

  std::ifstream in(expected_path);
  json expected;
  if (in) {
    try {
      expected = json::parse(in);
    } catch (const json::parse_error& e) {
      throw problems::InputError(expected_path, 0, 0, "",
                                 std::string("not valid JSON: ") + e.what());
    }
  }
  const bool have_expected = expected.is_object();
  if (!have_expected) expected = json::object();
  const double cost_tol = expected.value("cost_tolerance", 1e-6),
               p_tol = expected.value("p_tolerance", 1e-6);
  // A sampled problem has more solutions than its starts find (three_robots: 139 distinct from
  // 1000 starts, most found once), so the rarely found ones and p* change with any change of the
  // arithmetic. Only the solutions found at least `robust_hits` times are compared then: each must
  // be found again with its class and cost; p* is not compared.
  const bool sampled = expected.value("sampled", false);
  const int robust_hits = expected.value("robust_hits", 3);
  auto same = [&](const std::string& cls, double cost, size_t k) {
    return cls == now.solutions[k].first &&
           std::abs(cost - now.solutions[k].second) <= cost_tol * std::max(1.0, std::abs(cost));
  };
  if (have_expected && sampled) {
    for (const auto& e : expected.value("solutions", json::array())) {
      if (e.value("hits", 0) < robust_hits) continue;
      const std::string cls = e.value("class", "");
      const double cost = e.value("team_cost", 0.0);
      bool found = false;
      for (size_t k = 0; k < now.solutions.size() && !found; ++k) found = same(cls, cost, k);
      if (!found) {
        char b[200];
        std::snprintf(b, sizeof b, "the %s solution of cost %.9f (found %d times) is missing",
                      cls.c_str(), cost, e.value("hits", 0));
        problems.push_back(b);
      }
    }
  } else if (have_expected) {
    const auto sols = expected.value("solutions", json::array());
    if (sols.size() != now.solutions.size())
      problems.push_back(std::to_string(now.solutions.size()) + " distinct solutions, expected " +
                         std::to_string(sols.size()));
    for (size_t k = 0; k < std::min(sols.size(), now.solutions.size()); ++k) {
      const std::string cls = sols[k].value("class", "");
      const double cost = sols[k].value("team_cost", 0.0);
      if (!same(cls, cost, k)) {
        char b[200];
        std::snprintf(b, sizeof b, "solution %zu (by cost): %s %.9f, expected %s %.9f", k,
                      now.solutions[k].first.c_str(), now.solutions[k].second, cls.c_str(), cost);
        problems.push_back(b);
      }
    }
    const auto lead = expected.value("leading_intervals", json::array());
    for (size_t k = 0; k < lead.size(); ++k) {
      const auto stages = lead[k].value("stages", std::vector<int>{});
      const double p = lead[k].value("p", 0.0);
      // Among the leading intervals up to ties: its mass is as expected and at least that of
      // the last leading interval now.
      const auto it = std::find_if(now.all.begin(), now.all.end(),
                                   [&](const auto& x) { return x.first == stages; });
      const double last = now.leading.empty() ? 0.0 : now.leading.back().second;
      if (it == now.all.end() || std::abs(it->second - p) > p_tol || it->second < last - p_tol) {
        char b[200];
        std::snprintf(
            b, sizeof b, "p*%s = %.6f expected among the leading intervals, found %s",
            stages_text(stages).c_str(), p,
            it == now.all.end() ? "no such interval" : std::to_string(it->second).c_str());
        problems.push_back(b);
      }
    }
  }
  if (have_expected) {
    if (now.worst_residual > expected.value("residual_bound", 1e-9))
      problems.push_back("natural residual " + std::to_string(now.worst_residual) +
                         " above the bound");
    if (now.most_iterations > expected.value("iteration_ceiling", 1 << 30))
      problems.push_back(std::to_string(now.most_iterations) + " iterations, above the ceiling " +
                         std::to_string(expected.value("iteration_ceiling", 0)));
  }

  if (vm.count("update")) {
    // An expected outcome is a reference only when independent checks confirmed it: the report
    // must come from `analyze --checks` with every check passed.
    const auto& doc = report.document();
    if (!doc.contains("checks") || !doc["checks"].is_object() ||
        !doc["checks"].value("all_passed", false))
      throw CommandFailure(
          vm["report"].as<std::string>() +
          ": not written: an expected outcome is only (re)generated from a report whose "
          "cross-checks passed (run `coordkit analyze --checks`; see its checks section)");
    ojson e;
    e["schema"] = "coordkit.expected";
    e["schema_version"] = 1;
    e["problem"] = report.get<std::string>(report.at(report.document(), "problem", "report"),
                                           "file", "problem");
    if (sampled) {
      e["sampled"] = true;
      e["robust_hits"] = robust_hits;
    }
    e["cost_tolerance"] = cost_tol;
    e["p_tolerance"] = p_tol;
    e["residual_bound"] = 1e-9;
    e["iteration_ceiling"] = std::max(20, 2 * now.most_iterations);
    ojson sols = ojson::array();
    for (size_t k = 0; k < now.solutions.size(); ++k)
      sols.push_back({{"class", now.solutions[k].first},
                      {"team_cost", now.solutions[k].second},
                      {"hits", now.hits[k]}});
    e["solutions"] = sols;
    ojson lead = ojson::array();
    for (const auto& [stages, p] : now.leading) lead.push_back({{"stages", stages}, {"p", p}});
    e["leading_intervals"] = lead;
    write_json(expected_path, e);
    if (!have_expected) {
      std::cout << expected_path << ": written\n";
    } else if (problems.empty()) {
      std::cout << expected_path << ": unchanged within tolerances\n";
    } else {
      std::cout << expected_path << ": updated; what changed:\n";
      for (const auto& p : problems) std::cout << "  " << p << '\n';
    }
    return kOk;
  }
  if (!have_expected)
    throw problems::InputError(expected_path, 0, 0, "",
                               "cannot read the expected outcome (create it with --update)");
  if (expected.value("schema", "") != "coordkit.expected" ||
      expected.value("schema_version", 0) != 1)
    throw problems::InputError(expected_path, 0, 0, "",
                               "not a coordkit.expected file of schema version 1");
  if (problems.empty()) {
    std::cout << expected_path << ": as expected (" << now.solutions.size() << " solutions, "
              << now.leading.size() << " leading intervals)\n";
    return kOk;
  }
  std::cout << expected_path << ": " << problems.size() << " differences\n";
  for (const auto& p : problems) std::cout << "  " << p << '\n';
  return kFailure;
}

}  // namespace coordkit::app
