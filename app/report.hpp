#pragma once
// The analysis report (docs/report.md): everything `coordkit analyze` found, as JSON.
#include <nlohmann/json.hpp>
#include <string>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/checks.hpp"

namespace coordkit::app {

inline constexpr int kReportSchemaVersion = 1;

// `checks` (optional) adds the cross-checks of `coordkit analyze --checks`.
nlohmann::ordered_json make_report(const problems::CompiledGame& game,
                                   const std::string& problem_file,
                                   const interval::Analysis& analysis,
                                   const interval::CrossChecks* checks = nullptr);

// Why an analysis found no solution: the failed starts by status and, when starts ended at
// points of local infeasibility, the first of them with its largest violation.
std::string no_solution_message(const solvers::MultistartResult& m);

// A short human-readable summary (solutions and the intervals with the most mass).
// For a general-sum game, whether it is a potential game, in words (one line; "" for a team game).
std::string general_sum_note(const problems::CompiledGame& game);
std::string summary_table(const problems::CompiledGame& game, const interval::Analysis& analysis);

}  // namespace coordkit::app
