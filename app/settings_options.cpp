#include "settings_options.hpp"

#include <algorithm>

namespace coordkit::app {

namespace {

using json = nlohmann::ordered_json;

bool wanted(const interval::SettingSpec& spec, const std::vector<std::string>& keys) {
  if (spec.option.empty()) return false;
  return keys.empty() || std::find(keys.begin(), keys.end(), spec.key) != keys.end();
}

json to_json(const interval::SettingValue& v) {
  return std::visit([](const auto& x) { return json(x); }, v);
}

}  // namespace

void add_setting_options(po::options_description& d, const std::vector<std::string>& keys) {
  for (const auto& spec : interval::setting_specs()) {
    if (!wanted(spec, keys)) continue;
    const std::string help = spec.help + " (file: analysis." + spec.key + ")";
    if (spec.switch_value)
      d.add_options()(spec.option.c_str(), help.c_str());
    else
      d.add_options()(spec.option.c_str(), po::value<std::string>(), help.c_str());
  }
}

void apply_setting_options(const po::variables_map& vm, interval::RunSettings& s) {
  for (const auto& spec : interval::setting_specs()) {
    if (spec.option.empty() || !vm.count(spec.option)) continue;
    if (spec.switch_value) {
      spec.set(s, *spec.switch_value);
      continue;
    }
    const std::string text = vm[spec.option].as<std::string>();
    std::string error;
    const auto v = interval::parse_setting(spec, text, std::nullopt, error);
    if (!v) throw UsageError("--" + spec.option + ": " + error);
    spec.set(s, *v);
  }
}

void check_nominal_names(const problems::Game& game, const problems::CompiledGame& cg,
                         const po::variables_map& vm, const interval::RunSettings& s) {
  const std::string& text = s.analysis.coordination.nominal_q;
  if (text.empty()) return;
  int offset = -1;
  const std::string why = interval::check_nominal(cg, text, &offset);
  if (why.empty()) return;
  const problems::SettingEntry* e = game.analysis.find("nominal_q");
  if (vm.count("nominal-q") || !e) throw UsageError("--nominal-q '" + text + "': " + why);
  throw problems::InputError(e->where, offset, "nominal_q: " + why);
}

json settings_json(const interval::RunSettings& s) {
  json j = json::object();
  for (const auto& spec : interval::setting_specs()) {
    if (spec.report_key.empty()) continue;
    json& section = spec.section.empty() ? j : j[spec.section];
    section[spec.report_key] = to_json(spec.get(s));
  }
  json overrides = json::object();
  for (const auto& [k, v] : s.analysis.multistart.distribution.overrides) overrides[k] = v;
  j["multistart"]["scale_overrides"] = overrides;
  const auto& c = s.analysis.coordination;
  j["coordination"]["q"] = c.q ? "given" : !c.nominal_q.empty() ? "expression" : "uniform";
  return j;
}

void settings_from_json(const nlohmann::json& settings, const std::string& report,
                        interval::RunSettings& s) {
  for (const auto& spec : interval::setting_specs()) {
    if (spec.report_key.empty()) continue;
    const nlohmann::json* section = &settings;
    if (!spec.section.empty()) {
      if (!settings.contains(spec.section) || !settings[spec.section].is_object()) continue;
      section = &settings[spec.section];
    }
    if (!section->contains(spec.report_key)) continue;
    const nlohmann::json& v = (*section)[spec.report_key];
    const std::string where =
        "settings." + (spec.section.empty() ? "" : spec.section + ".") + spec.report_key;
    std::string text;
    if (v.is_string())
      text = v.get<std::string>();
    else if (v.is_boolean())
      text = v.get<bool>() ? "true" : "false";
    else if (v.is_number_unsigned())
      text = std::to_string(v.get<std::uint64_t>());
    else if (v.is_number_integer())
      text = std::to_string(v.get<long long>());
    else if (v.is_number_float())
      text = interval::format_setting(v.get<double>());
    else
      throw problems::InputError(
          report, 0, 0, "",
          "malformed report: " + where + ": expected a value, got " + std::string(v.type_name()));
    std::string error;
    const auto parsed = interval::parse_setting(spec, text, std::nullopt, error);
    if (!parsed)
      throw problems::InputError(report, 0, 0, "", "malformed report: " + where + ": " + error);
    spec.set(s, *parsed);
  }
}

}  // namespace coordkit::app
