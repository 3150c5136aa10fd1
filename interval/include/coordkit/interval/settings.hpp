#pragma once
// Every setting of an analysis (and of `coordkit solve`) in one table: its key in a problem
// file's `analysis:` section, its command-line option, its type and accepted range, where it lives
// in RunSettings (and so its default, the struct's initial value) and where the report echoes it.
// The file loader's values, the CLI, the report's `settings` section and `coordkit verify`'s
// reconstruction all go through this table: a new setting is one entry here.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/game.hpp"
#include "coordkit/problems/mcp_model.hpp"

namespace coordkit::interval {

// What the table writes into: the analysis, and what only `coordkit solve` reads.
struct RunSettings {
  AnalysisSettings analysis;
  double solution_tolerance = 1e-6;  // relative distance at which solve matches a known solution
};

enum class SettingType {
  Flag,     // true or false
  Integer,  // a whole number in [low, high]
  Seed,     // a whole number in [0, 2^64 - 1]
  Number,   // a finite number in the range (low, high), each end open or closed
  Choice,   // one of `choices`
  Text,     // any text (an expression), checked by `check`
};

using SettingValue = std::variant<bool, long long, std::uint64_t, double, std::string>;

struct SettingSpec {
  std::string key;         // analysis.<key> in a problem file
  std::string option;      // --<option> on the command line; empty: file only
  std::string section;     // the report's settings.<section>.<report_key> ("": settings.<key>)
  std::string report_key;  // empty: not echoed
  SettingType type = SettingType::Number;
  double low = 0, high = 0;  // Integer, Number
  bool low_open = false, high_open = false;
  std::vector<std::string> choices;  // Choice
  // Other spellings of a choice, read as the choice: what older reports echoed.
  std::vector<std::pair<std::string, std::string>> aliases;
  std::string expected;  // "expected <this> for <key>" in errors
  std::string help;      // the command line's help text
  // A command-line switch without a value: sets the flag to this.
  std::optional<bool> switch_value;
  // Text: "" when the text is acceptable, else why not, with the character offset in `offset`.
  std::function<std::string(std::string_view, int& offset)> check;
  std::function<void(RunSettings&, const SettingValue&)> set;
  std::function<SettingValue(const RunSettings&)> get;
};

// The table, in the order settings are applied and echoed.
const std::vector<SettingSpec>& setting_specs();
const SettingSpec* find_setting(std::string_view key);

// `text` as a value of `spec` (a file's scalar, a command-line value or a report's value);
// `number` is the text's value as a constant expression when the caller evaluated one.
// nullopt and `error` ("expected ... for key, got '...'") when it is not one.
std::optional<SettingValue> parse_setting(const SettingSpec& spec, std::string_view text,
                                          std::optional<double> number, std::string& error);
std::string format_setting(const SettingValue& v);  // as text, numbers to round-trip precision

// The file's analysis section applied over `s`, in table order. Throws problems::InputError at
// the key or value: an unknown key, a value of the wrong type or out of range.
void apply_file_settings(const problems::AnalysisSettings& file, RunSettings& s);
// The defaults, then the file's analysis section (throws as above).
RunSettings file_settings(const problems::Game& game);
RunSettings file_settings(const problems::McpModel& model);

}  // namespace coordkit::interval
