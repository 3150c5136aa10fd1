#include "coordkit/interval/settings.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace coordkit::interval {

namespace {

constexpr double kIntMax = std::numeric_limits<int>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
T as(const SettingValue& v) {
  if (const auto* x = std::get_if<T>(&v)) return *x;
  throw std::logic_error("settings: a value of the wrong type for its entry");
}

// The fields every entry has.
SettingSpec entry(std::string key, std::string section, std::string report_key, SettingType type,
                  std::string expected, std::string help) {
  SettingSpec s;
  s.key = std::move(key);
  s.section = std::move(section);
  s.report_key = std::move(report_key);
  s.type = type;
  s.expected = std::move(expected);
  s.help = std::move(help);
  return s;
}

// Builders for the entries of each type; `field` maps RunSettings to the member (get() reads it
// through the same accessor, hence the const_cast: it never writes).
template <class Field>
SettingSpec flag(std::string key, std::string section, std::string report_key, Field field,
                 std::string help = "") {
  SettingSpec s = entry(std::move(key), std::move(section), std::move(report_key),
                        SettingType::Flag, "true or false", std::move(help));
  s.set = [field](RunSettings& r, const SettingValue& v) { field(r) = as<bool>(v); };
  s.get = [field](const RunSettings& r) {
    return SettingValue(field(const_cast<RunSettings&>(r)));
  };
  return s;
}

template <class Field>
SettingSpec integer(std::string key, std::string section, std::string report_key, double low,
                    double high, std::string expected, Field field, std::string help = "") {
  SettingSpec s = entry(std::move(key), std::move(section), std::move(report_key),
                        SettingType::Integer, std::move(expected), std::move(help));
  s.low = low;
  s.high = high;
  s.set = [field](RunSettings& r, const SettingValue& v) {
    field(r) = static_cast<std::remove_reference_t<decltype(field(r))>>(as<long long>(v));
  };
  s.get = [field](const RunSettings& r) {
    return SettingValue(static_cast<long long>(field(const_cast<RunSettings&>(r))));
  };
  return s;
}

template <class Field>
SettingSpec number(std::string key, std::string section, std::string report_key, double low,
                   bool low_open, double high, bool high_open, std::string expected, Field field,
                   std::string help = "") {
  SettingSpec s = entry(std::move(key), std::move(section), std::move(report_key),
                        SettingType::Number, std::move(expected), std::move(help));
  s.low = low;
  s.low_open = low_open;
  s.high = high;
  s.high_open = high_open;
  s.set = [field](RunSettings& r, const SettingValue& v) { field(r) = as<double>(v); };
  s.get = [field](const RunSettings& r) {
    return SettingValue(field(const_cast<RunSettings&>(r)));
  };
  return s;
}

SettingSpec positive(std::string key, std::string section, std::string report_key,
                     std::function<double&(RunSettings&)> field, std::string help = "") {
  return number(std::move(key), std::move(section), std::move(report_key), 0, true, kInf, true,
                "a finite positive number", std::move(field), std::move(help));
}

SettingSpec relative(std::string key, std::string section, std::string report_key,
                     std::function<double&(RunSettings&)> field, std::string help = "") {
  return number(std::move(key), std::move(section), std::move(report_key), 0, true, 1, true,
                "a relative tolerance in (0, 1)", std::move(field), std::move(help));
}

// A choice among the names of an enumeration, in the order of its values.
template <class Enum>
SettingSpec choice(std::string key, std::string section, std::string report_key,
                   std::vector<std::string> names, std::function<Enum&(RunSettings&)> field,
                   std::string help = "") {
  std::string expected;
  for (size_t i = 0; i < names.size(); ++i) expected += (i ? ", '" : "'") + names[i] + "'";
  SettingSpec s = entry(std::move(key), std::move(section), std::move(report_key),
                        SettingType::Choice, std::move(expected), std::move(help));
  s.choices = names;
  s.set = [field, names](RunSettings& r, const SettingValue& v) {
    const std::string& name = as<std::string>(v);
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) field(r) = static_cast<Enum>(i);
  };
  s.get = [field, names](const RunSettings& r) {
    return SettingValue(names[static_cast<size_t>(field(const_cast<RunSettings&>(r)))]);
  };
  return s;
}

SettingSpec with_option(SettingSpec s, std::string option, std::optional<bool> switch_value = {}) {
  s.option = std::move(option);
  s.switch_value = switch_value;
  return s;
}

std::vector<SettingSpec> build_table() {
  using R = RunSettings;
  auto ms = [](R& r) -> solvers::MultistartSettings& { return r.analysis.multistart; };
  auto nw = [](R& r) -> solvers::SemismoothNewtonSettings& { return r.analysis.multistart.newton; };
  std::vector<SettingSpec> t;
  // The multistart (solvers/multistart.hpp).
  t.push_back(with_option(
      integer(
          "starts", "multistart", "starts", 0, kIntMax,
          "the number of starts (an integer >= 0; an analysis needs 1)",
          [ms](R& r) -> int& { return ms(r).starts; }, "number of random starts (default 1000)"),
      "starts"));
  {
    SettingSpec s;
    s.key = s.report_key = s.option = "seed";
    s.section = "multistart";
    s.type = SettingType::Seed;
    s.expected = "an integer from 0 to 18446744073709551615";
    s.help = "seed of the starts (default 1)";
    s.set = [ms](R& r, const SettingValue& v) { ms(r).seed = as<std::uint64_t>(v); };
    s.get = [ms](const R& r) { return SettingValue(ms(const_cast<R&>(r)).seed); };
    t.push_back(std::move(s));
  }
  t.push_back(with_option(
      choice<solvers::StartDistribution::Kind>(
          "distribution", "multistart", "distribution", {"normal", "uniform"},
          [ms](R& r) -> solvers::StartDistribution::Kind& { return ms(r).distribution.kind; },
          "start distribution: normal (default) or uniform"),
      "distribution"));
  t.push_back(with_option(positive(
                              "scale", "multistart", "scale",
                              [ms](R& r) -> double& { return ms(r).distribution.scale; },
                              "standard deviation (normal) or half-width (uniform) of the "
                              "starts (default 1)"),
                          "scale"));
  t.push_back(
      with_option(number(
                      "multiplier_scale", "multistart", "multiplier_scale", 0, false, kInf, true,
                      "a finite number >= 0",
                      [ms](R& r) -> double& { return ms(r).distribution.multiplier_scale; },
                      "scale of the starting multipliers (default 0: multipliers start at 0)"),
                  "multiplier-scale"));
  t.push_back(
      with_option(choice<bool>(
                      "start_states", "multistart", "start_states", {"random", "dynamics"},
                      [ms](R& r) -> bool& { return ms(r).distribution.states_follow_dynamics; },
                      "states of a random start: drawn like the controls, or following the "
                      "dynamics from them (default)"),
                  "start-states"));
  t.push_back(
      with_option(choice<bool>(
                      "start_centre", "multistart", "start_centre", {"zero", "given"},
                      [ms](R& r) -> bool& { return ms(r).distribution.around_given; },
                      "random starts around zero (default) or around the given starts (--start): "
                      "perturbations of initial guesses"),
                  "start-centre"));
  t.push_back(positive("duplicate_tolerance", "multistart", "duplicate_tolerance",
                       [ms](R& r) -> double& { return ms(r).duplicate_tolerance; }));
  t.push_back(with_option(flag(
                              "symmetry_completion", "multistart", "symmetry_completion",
                              [ms](R& r) -> bool& { return ms(r).symmetry_completion; },
                              "do not add the mirror images of solutions"),
                          "no-symmetry", false));
  t.push_back(with_option(flag(
                              "interior_point_rescue", "multistart", "interior_point_rescue",
                              [ms](R& r) -> bool& { return ms(r).interior_point_rescue; },
                              "no Ipopt rescue of starts that Newton and its restarts fail"),
                          "no-interior-point-rescue", false));
  t.push_back(with_option(flag(
                              "until_stable", "multistart", "until_stable",
                              [ms](R& r) -> bool& { return ms(r).until_stable; },
                              "add rounds of starts until a round finds no new solution"),
                          "until-stable", true));
  t.push_back(with_option(
      integer(
          "max_starts", "multistart", "max_starts", 1, kIntMax,
          "a number of starts (an integer >= 1)", [ms](R& r) -> int& { return ms(r).max_starts; },
          "at most this many starts with --until-stable (default 20000)"),
      "max-starts"));
  // Not echoed with the settings: reports do not depend on the thread count (the starts section
  // records the threads used).
  t.push_back(
      with_option(integer(
                      "threads", "", "", 0, 4096, "a number of threads from 0 (all) to 4096",
                      [ms](R& r) -> int& { return ms(r).threads; },
                      "threads (default 0: all hardware threads)"),
                  "threads"));
  // The search (interval/analysis.hpp) and deflation.
  t.push_back(with_option(choice<Search>(
                              "search", "", "search", {"multistart", "deflation", "both"},
                              [](R& r) -> Search& { return r.analysis.search; },
                              "multistart (default), deflation, or both"),
                          "search"));
  auto df = [](R& r) -> solvers::DeflationSettings& { return r.analysis.deflation; };
  t.push_back(with_option(integer(
                              "deflation_starts", "deflation", "starts", 0, kIntMax,
                              "a number of deflation starts (an integer >= 0)",
                              [df](R& r) -> int& { return df(r).starts; },
                              "deflated searches from the first starts (default 20)"),
                          "deflation-starts"));
  t.push_back(with_option(
      positive(
          "deflation_power", "deflation", "power", [df](R& r) -> double& { return df(r).power; },
          "deflation power p (default 3)"),
      "deflation-power"));
  t.push_back(with_option(
      number(
          "deflation_shift", "deflation", "shift", 0, false, kInf, true, "a finite shift >= 0",
          [df](R& r) -> double& { return df(r).shift; }, "deflation shift (default 1)"),
      "deflation-shift"));
  t.push_back(integer("max_deflations", "deflation", "max_deflations", 1, kIntMax,
                      "a number of deflations (an integer >= 1)",
                      [df](R& r) -> int& { return df(r).max_deflations; }));
  t.push_back(with_option(integer(
                              "deflation_round", "deflation", "round", 1, kIntMax,
                              "a number of starts per round (an integer >= 1)",
                              [df](R& r) -> int& { return df(r).round; },
                              "deflated searches run in parallel per round (default 8)"),
                          "deflation-round"));
  t.push_back(choice<bool>("deflation_norm", "deflation", "norm", {"decision", "all"},
                           [df](R& r) -> bool& { return df(r).all_variables; }));
  t.back().aliases = {{"decision variables", "decision"}, {"all MCP variables", "all"}};
  // The semismooth Newton solver (solvers/semismooth_newton.hpp).
  t.push_back(with_option(
      positive(
          "tolerance", "newton", "tolerance", [nw](R& r) -> double& { return nw(r).tolerance; },
          "natural residual accepted as a solution (default 1e-10)"),
      "tolerance"));
  t.push_back(with_option(integer(
                              "max_iterations", "newton", "max_iterations", 1, kIntMax,
                              "an iteration limit (an integer >= 1)",
                              [nw](R& r) -> int& { return nw(r).max_iterations; },
                              "Newton iterations per solve (default 200)"),
                          "max-iterations"));
  t.push_back(positive("max_seconds", "newton", "max_seconds",
                       [nw](R& r) -> double& { return nw(r).max_seconds; }));
  t.push_back(integer("nonmonotone_memory", "newton", "nonmonotone_memory", 1, 1000,
                      "a memory from 1 (monotone) to 1000",
                      [nw](R& r) -> int& { return nw(r).nonmonotone_memory; }));
  t.push_back(
      flag("penalized", "newton", "penalized", [nw](R& r) -> bool& { return nw(r).penalized; }));
  t.push_back(
      with_option(choice<solvers::SmoothingPhase>(
                      "smoothing", "newton", "smoothing", {"auto", "on", "off"},
                      [nw](R& r) -> solvers::SmoothingPhase& { return nw(r).smoothing; },
                      "smoothing phase for given starts: auto (default: problems with at least "
                      "smoothing_min_pairs bounded components), on, off"),
                  "smoothing"));
  t.push_back(integer("smoothing_min_pairs", "newton", "smoothing_min_pairs", 0, kIntMax,
                      "a number of bounded components (an integer >= 0)",
                      [nw](R& r) -> int& { return nw(r).smoothing_min_pairs; }));
  t.push_back(positive("smoothing_start", "newton", "smoothing_start",
                       [nw](R& r) -> double& { return nw(r).smoothing_start; }));
  t.push_back(number("smoothing_reduction", "newton", "smoothing_reduction", 0, true, 1, true,
                     "a number in (0, 1)",
                     [nw](R& r) -> double& { return nw(r).smoothing_reduction; }));
  t.push_back(choice<solvers::LinearSolverChoice>(
      "linear_solver", "newton", "linear_solver", {"automatic", "dense-lu", "klu"},
      [nw](R& r) -> solvers::LinearSolverChoice& { return nw(r).linear_solver; }));
  t.push_back(with_option(
      integer(
          "proximal_stages", "newton", "proximal_stages", 0, 10000, "0 (off) or more stages",
          [nw](R& r) -> int& { return nw(r).proximal_stages; },
          "stages of proximal perturbation after a given start's restarts fail "
          "(default 30; 0: none)"),
      "proximal-stages"));
  t.push_back(number("near_miss_residual", "newton", "near_miss_residual", 0, false, kInf, true,
                     "a residual >= 0 (0: no smoothing restart)",
                     [nw](R& r) -> double& { return nw(r).near_miss_residual; }));
  t.push_back(integer("dense_threshold", "newton", "dense_threshold", 0, kIntMax,
                      "a dimension (an integer >= 0)",
                      [nw](R& r) -> int& { return nw(r).dense_threshold; }));
  {
    // Sets both stagnation tests (0 turns off the gradient test too), so it comes before
    // stagnation_gradient: a file that gives both keeps its gradient.
    SettingSpec s = integer(
        "stagnation_iterations", "newton", "stagnation_iterations", 0, kIntMax,
        "0 (no fail fast) or more steps",
        [nw](R& r) -> int& { return nw(r).stagnation_iterations; },
        "monotone steps without progress before a solve stops (default 5; "
        "0: never)");
    s.set = [nw](R& r, const SettingValue& v) {
      solvers::set_fail_fast(nw(r), static_cast<int>(as<long long>(v)));
    };
    t.push_back(with_option(std::move(s), "stagnation-iterations"));
  }
  t.push_back(number("stagnation_gradient", "newton", "stagnation_gradient", 0, false, 1, true,
                     "a number in [0, 1)",
                     [nw](R& r) -> double& { return nw(r).stagnation_gradient; }));
  t.push_back(number("stagnation_decrease", "newton", "stagnation_decrease", 0, true, 1, true,
                     "a number in (0, 1)",
                     [nw](R& r) -> double& { return nw(r).stagnation_decrease; }));
  t.push_back(number("stagnation_step", "newton", "stagnation_step", 0, true, 1, false,
                     "a number in (0, 1]",
                     [nw](R& r) -> double& { return nw(r).stagnation_step; }));
  // The classification (classify/).
  t.push_back(relative("relative_tolerance", "second_order", "relative_tolerance",
                       [](R& r) -> double& { return r.analysis.second_order.relative_tolerance; }));
  t.push_back(
      with_option(relative(
                      "activity_tolerance", "second_order", "activity_tolerance",
                      [](R& r) -> double& { return r.analysis.activity.activity_tolerance; },
                      "relative tolerance of an active constraint (default 1e-8)"),
                  "activity-tolerance"));
  t.push_back(
      with_option(relative(
                      "multiplier_tolerance", "second_order", "multiplier_tolerance",
                      [](R& r) -> double& { return r.analysis.activity.multiplier_tolerance; },
                      "relative tolerance of a zero multiplier (default 1e-8)"),
                  "multiplier-tolerance"));
  t.push_back(with_option(relative(
                              "team_kkt_tolerance", "second_order", "team_kkt_tolerance",
                              [](R& r) -> double& { return r.analysis.team_kkt.tolerance; },
                              "relative residual of the team's KKT test (default 1e-6)"),
                          "team-kkt-tolerance"));
  t.push_back(with_option(
      choice<classify::ConeRoute>(
          "cone_route", "second_order", "cone_route", {"auto", "dense", "sparse", "staged"},
          [](R& r) -> classify::ConeRoute& { return r.analysis.cone.route; },
          "critical-cone tests: auto (default; dense up to dense_limit "
          "variables, the stage recursion for larger interval tests), dense, sparse "
          "or staged"),
      "cone-route"));
  t.push_back(integer("dense_limit", "second_order", "dense_limit", 0, kIntMax,
                      "a number of variables (an integer >= 0)",
                      [](R& r) -> int& { return r.analysis.cone.dense_limit; }));
  t.push_back(positive("regularization", "second_order", "regularization",
                       [](R& r) -> double& { return r.analysis.cone.regularization; }));
  t.push_back(integer("max_weak", "second_order", "max_weak", 0, 20, "an integer from 0 to 20",
                      [](R& r) -> int& { return r.analysis.cone.max_weak; }));
  // The coordination problem (interval/coordination.hpp).
  t.push_back(with_option(choice<Family>(
                              "family", "coordination", "family", {"contiguous", "all-subsets"},
                              [](R& r) -> Family& { return r.analysis.coordination.family; },
                              "intervals: contiguous (default) or all-subsets"),
                          "family"));
  t.push_back(choice<CoordinationCost>(
      "coordination_cost", "coordination", "cost", {"length", "constant", "squared-length"},
      [](R& r) -> CoordinationCost& { return r.analysis.coordination.cost; }));
  t.push_back(positive("cost_scale", "coordination", "cost_scale",
                       [](R& r) -> double& { return r.analysis.coordination.cost_scale; }));
  t.push_back(number(
      "pays_threshold", "coordination", "pays_threshold", 0, true, 1, true, "a number in (0, 1)",
      [](R& r) -> double& { return r.analysis.coordination.pays_threshold; },
      "the price of communication: coordinating stops paying where it saves less "
      "than this share of what it could (default 0.01)"));
  {
    SettingSpec s = entry("nominal_q", "coordination", "nominal_q", SettingType::Text,
                          "an expression of start, end, length, size, distance, T and the "
                          "parameters",
                          "the nominal distribution q as an expression of the set S "
                          "(normalised; default: uniform)");
    // The syntax here; the names when the game is known (run_analysis, `coordkit check`).
    s.check = [](std::string_view text, int& offset) -> std::string {
      if (text.empty()) return {};  // the default: uniform
      try {
        problems::parse_expression(text);
      } catch (const problems::ExprSyntaxError& e) {
        offset = e.offset();
        return e.what();
      }
      return {};
    };
    s.set = [](R& r, const SettingValue& v) {
      r.analysis.coordination.nominal_q = as<std::string>(v);
    };
    s.get = [](const R& r) { return SettingValue(r.analysis.coordination.nominal_q); };
    t.push_back(with_option(std::move(s), "nominal-q"));
  }
  t.push_back(with_option(flag(
                              "weight_by_hits", "coordination", "weight_by_hits",
                              [](R& r) -> bool& { return r.analysis.coordination.weight_by_hits; },
                              "fbar(S) as the mean over converged starts, not distinct solutions"),
                          "weight-by-hits", true));
  t.push_back(with_option(
      integer(
          "miscoordination_profiles", "", "miscoordination_profiles", 0, kIntMax,
          "a number of profiles (an integer >= 0)",
          [](R& r) -> long long& { return r.analysis.miscoordination_profiles; },
          "the cost of miscoordination: mixed profiles evaluated exactly up to this many, "
          "sampled beyond (default 20000; 0: off)"),
      "miscoordination-profiles"));
  // General-sum coordination (interval/coordinated_equilibria.hpp).
  t.push_back(
      with_option(flag(
                      "coordinated_equilibria", "coordinated_equilibria", "enabled",
                      [](R& r) -> bool& { return r.analysis.equilibria.enabled; },
                      "SOL_S from the equilibria of the partially coordinated games (general-sum "
                      "coordination): the team chooses the controls of S jointly"),
                  "coordinated-equilibria", true));
  t.push_back(with_option(
      choice<Coalitions>(
          "coalitions", "coordinated_equilibria", "coalitions", {"team", "pairs", "all"},
          [](R& r) -> Coalitions& { return r.analysis.equilibria.coalitions; },
          "who coordinates: team (default: every agent), pairs (every pair and "
          "the team) or all (every coalition of two or more); implies "
          "--coordinated-equilibria"),
      "coalitions"));
  t.push_back(with_option(integer(
                              "coordinated_starts", "coordinated_equilibria", "starts", 0, kIntMax,
                              "a number of starts (an integer >= 0)",
                              [](R& r) -> int& { return r.analysis.equilibria.starts; },
                              "random starts per set of the partially coordinated games "
                              "(default 20), beside the game's solutions"),
                          "coordinated-starts"));
  // coordkit solve.
  t.push_back(
      positive("solution_tolerance", "", "", [](R& r) -> double& { return r.solution_tolerance; }));
  return t;
}

bool parse_whole(std::string_view text, double& v) {
  const std::string s(text);
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

bool in_range(const SettingSpec& spec, double v) {
  const bool above = spec.low_open ? v > spec.low : v >= spec.low;
  const bool below = spec.high_open ? v < spec.high : v <= spec.high;
  return std::isfinite(v) && above && below;
}

}  // namespace

const std::vector<SettingSpec>& setting_specs() {
  static const std::vector<SettingSpec> table = build_table();
  return table;
}

const SettingSpec* find_setting(std::string_view key) {
  for (const auto& s : setting_specs())
    if (s.key == key) return &s;
  return nullptr;
}

std::optional<SettingValue> parse_setting(const SettingSpec& spec, std::string_view text,
                                          std::optional<double> number, std::string& error) {
  error = "expected " + spec.expected + " for " + spec.key + ", got '" + std::string(text) + "'";
  switch (spec.type) {
    case SettingType::Flag:
      if (text == "true" || text == "false") return SettingValue(text == "true");
      return std::nullopt;
    case SettingType::Text: {
      int offset = 0;
      if (spec.check) {
        if (const std::string why = spec.check(text, offset); !why.empty()) {
          error = spec.key + " '" + std::string(text) + "': " + why;
          return std::nullopt;
        }
      }
      return SettingValue(std::string(text));
    }
    case SettingType::Choice:
      for (const auto& c : spec.choices)
        if (text == c) return SettingValue(c);
      for (const auto& [alias, c] : spec.aliases)
        if (text == alias) return SettingValue(c);
      return std::nullopt;
    case SettingType::Integer: {
      long long v = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
      if (static_cast<double>(v) < spec.low || static_cast<double>(v) > spec.high)
        return std::nullopt;
      return SettingValue(v);
    }
    case SettingType::Seed: {
      std::uint64_t v = 0;
      if (!text.empty() && text.front() == '-') return std::nullopt;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
      return SettingValue(v);
    }
    case SettingType::Number: {
      double v = 0;
      if (number)
        v = *number;
      else if (!parse_whole(text, v))
        return std::nullopt;
      if (!in_range(spec, v)) return std::nullopt;
      return SettingValue(v);
    }
  }
  return std::nullopt;
}

std::string format_setting(const SettingValue& v) {
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* i = std::get_if<long long>(&v)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&v)) return std::to_string(*u);
  if (const auto* d = std::get_if<double>(&v)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", *d);
    return buf;
  }
  return std::get<std::string>(v);
}

void apply_file_settings(const problems::AnalysisSettings& file, RunSettings& s) {
  for (const auto& e : file.entries) {
    if (!find_setting(e.key)) {
      std::string known;
      for (const auto& spec : setting_specs()) known += (known.empty() ? "" : ", ") + spec.key;
      throw problems::InputError(e.key_where, -1,
                                 "unknown analysis setting '" + e.key + "' (expected one of " +
                                     known + ", scale_overrides)");
    }
  }
  for (const auto& spec : setting_specs()) {
    const problems::SettingEntry* e = file.find(spec.key);
    if (!e) continue;
    // A number that is no constant expression: its own error (an unknown name, say) says more.
    if (spec.type == SettingType::Number && !e->number && e->number_error) throw *e->number_error;
    std::string error;
    const auto v = parse_setting(spec, e->text, e->number, error);
    if (!v && spec.type == SettingType::Text && spec.check) {
      int offset = -1;
      spec.check(e->text, offset);
      throw problems::InputError(e->where, offset, error);
    }
    if (!v) throw problems::InputError(e->where, -1, error);
    spec.set(s, *v);
  }
  for (const auto& [name, v] : file.scale_overrides)
    s.analysis.multistart.distribution.overrides[name] = v;
}

RunSettings file_settings(const problems::Game& game) {
  RunSettings s;
  apply_file_settings(game.analysis, s);
  for (const auto& l : game.links) s.analysis.coordination.links.push_back({l.a, l.b, l.cost});
  return s;
}

RunSettings file_settings(const problems::McpModel& model) {
  RunSettings s;
  apply_file_settings(model.analysis, s);
  return s;
}

}  // namespace coordkit::interval
