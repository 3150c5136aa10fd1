#pragma once
// The settings table (interval/settings.hpp) on the command line and in the report: one option
// per table entry that has one, applied over the file's values; the report's `settings` section
// and its reading back (coordkit verify) from the same table.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "coordkit/interval/nominal.hpp"
#include "coordkit/interval/settings.hpp"

namespace coordkit::app {

// The options of the table's entries named in `keys` (all that have an option when empty).
void add_setting_options(po::options_description& d, const std::vector<std::string>& keys = {});
// The given options over `s`, in table order; a UsageError names the option and what it expects.
void apply_setting_options(const po::variables_map& vm, interval::RunSettings& s);

// nominal_q's names checked against the compiled game, before any search: an unknown name is an
// InputError at its place in the file (or a UsageError for --nominal-q).
void check_nominal_names(const problems::Game& game, const problems::CompiledGame& cg,
                         const boost::program_options::variables_map& vm,
                         const interval::RunSettings& s);

// settings.<section>.<report_key> for every echoed entry, plus the per-variable start scales and
// whether a nominal distribution q was given.
nlohmann::ordered_json settings_json(const interval::RunSettings& s);
// Every entry a report's settings section echoes, over `s` (entries it lacks keep their value);
// a value the table does not accept is an InputError naming `report` and the entry.
void settings_from_json(const nlohmann::json& settings, const std::string& report,
                        interval::RunSettings& s);

}  // namespace coordkit::app
