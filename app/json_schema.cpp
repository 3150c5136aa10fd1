#include "json_schema.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

namespace coordkit::app {

using nlohmann::json;

namespace {

const std::set<std::string>& known_keywords() {
  static const std::set<std::string> k{"$schema",
                                       "$id",
                                       "$defs",
                                       "$ref",
                                       "title",
                                       "description",
                                       "type",
                                       "properties",
                                       "required",
                                       "additionalProperties",
                                       "items",
                                       "minItems",
                                       "maxItems",
                                       "enum",
                                       "const",
                                       "minimum",
                                       "maximum",
                                       "exclusiveMinimum",
                                       "exclusiveMaximum",
                                       "anyOf"};
  return k;
}

bool is_integer(const json& v) {
  if (v.is_number_integer()) return true;
  if (!v.is_number_float()) return false;
  const double d = v.get<double>();
  return std::isfinite(d) && std::floor(d) == d;
}

bool has_type(const json& v, const std::string& type) {
  if (type == "object") return v.is_object();
  if (type == "array") return v.is_array();
  if (type == "string") return v.is_string();
  if (type == "number") return v.is_number();
  if (type == "integer") return is_integer(v);
  if (type == "boolean") return v.is_boolean();
  if (type == "null") return v.is_null();
  return false;
}

std::string type_name(const json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_null()) return "null";
  return is_integer(v) ? "an integer" : "a number";
}

std::string describe(const json& types) {
  if (types.is_string()) return types.get<std::string>();
  std::string s;
  for (size_t k = 0; k < types.size(); ++k)
    s += (k ? (k + 1 == types.size() ? " or " : ", ") : "") + types[k].get<std::string>();
  return s;
}

std::string member(const std::string& path, const std::string& key) {
  return path == "report" ? key : path + "." + key;
}

}  // namespace

JsonSchema::JsonSchema(json schema) : root_(std::move(schema)) { check_keywords(root_, "#"); }

void JsonSchema::check_keywords(const json& s, const std::string& where) const {
  if (s.is_boolean()) return;
  if (!s.is_object()) throw std::invalid_argument("schema " + where + ": not an object");
  for (const auto& [key, value] : s.items()) {
    if (!known_keywords().count(key))
      throw std::invalid_argument("schema " + where + ": keyword '" + key +
                                  "' is outside the supported subset");
    if (key == "properties" || key == "$defs") {
      for (const auto& [name, sub] : value.items())
        check_keywords(sub, where + "/" + key + "/" + name);
    } else if (key == "items" || key == "additionalProperties") {
      check_keywords(value, where + "/" + key);
    } else if (key == "anyOf") {
      for (size_t k = 0; k < value.size(); ++k)
        check_keywords(value[k], where + "/anyOf/" + std::to_string(k));
    } else if (key == "$ref") {
      resolve(s);  // throws on a reference outside #/$defs
    }
  }
}

const json& JsonSchema::resolve(const json& s) const {
  const std::string ref = s.at("$ref").get<std::string>();
  const std::string prefix = "#/$defs/";
  if (ref.rfind(prefix, 0) != 0 || !root_.contains("$defs") ||
      !root_["$defs"].contains(ref.substr(prefix.size())))
    throw std::invalid_argument("schema: unresolved reference '" + ref + "'");
  return root_["$defs"][ref.substr(prefix.size())];
}

std::optional<SchemaViolation> JsonSchema::first_violation(const json& document) const {
  SchemaViolation v;
  if (holds(root_, document, "report", v)) return std::nullopt;
  return v;
}

bool JsonSchema::holds(const json& s, const json& v, const std::string& path,
                       SchemaViolation& out) const {
  auto fail = [&](const std::string& at, const std::string& message) {
    out = {at, message};
    return false;
  };
  if (s.is_boolean()) return s.get<bool>() || fail(path, "is not allowed here");
  if (s.contains("$ref") && !holds(resolve(s), v, path, out)) return false;
  if (s.contains("type")) {
    const json& t = s["type"];
    bool ok = false;
    if (t.is_string()) {
      ok = has_type(v, t.get<std::string>());
    } else {
      for (const auto& one : t) ok = ok || has_type(v, one.get<std::string>());
    }
    if (!ok) return fail(path, "expected " + describe(t) + ", got " + type_name(v));
  }
  if (s.contains("enum")) {
    bool ok = false;
    for (const auto& e : s["enum"]) ok = ok || e == v;
    if (!ok) return fail(path, "expected one of " + s["enum"].dump() + ", got " + v.dump());
  }
  if (s.contains("const") && s["const"] != v)
    return fail(path, "expected " + s["const"].dump() + ", got " + v.dump());
  if (v.is_number()) {
    const double x = v.get<double>();
    if (s.contains("minimum") && !(x >= s["minimum"].get<double>()))
      return fail(path, "expected at least " + s["minimum"].dump() + ", got " + v.dump());
    if (s.contains("maximum") && !(x <= s["maximum"].get<double>()))
      return fail(path, "expected at most " + s["maximum"].dump() + ", got " + v.dump());
    if (s.contains("exclusiveMinimum") && !(x > s["exclusiveMinimum"].get<double>()))
      return fail(path, "expected more than " + s["exclusiveMinimum"].dump() + ", got " + v.dump());
    if (s.contains("exclusiveMaximum") && !(x < s["exclusiveMaximum"].get<double>()))
      return fail(path, "expected less than " + s["exclusiveMaximum"].dump() + ", got " + v.dump());
  }
  if (v.is_object()) {
    if (s.contains("required"))
      for (const auto& key : s["required"])
        if (!v.contains(key.get<std::string>()))
          return fail(path, "missing field '" + key.get<std::string>() + "'");
    const json* props = s.contains("properties") ? &s["properties"] : nullptr;
    for (const auto& [key, value] : v.items()) {
      if (props && props->contains(key)) {
        if (!holds((*props)[key], value, member(path, key), out)) return false;
      } else if (s.contains("additionalProperties")) {
        const json& extra = s["additionalProperties"];
        if (extra.is_boolean() && !extra.get<bool>())
          return fail(path, "unknown field '" + key + "'");
        if (!holds(extra, value, member(path, key), out)) return false;
      }
    }
  }
  if (v.is_array()) {
    if (s.contains("minItems") && v.size() < s["minItems"].get<size_t>())
      return fail(path, "expected at least " + s["minItems"].dump() + " elements, got " +
                            std::to_string(v.size()));
    if (s.contains("maxItems") && v.size() > s["maxItems"].get<size_t>())
      return fail(path, "expected at most " + s["maxItems"].dump() + " elements, got " +
                            std::to_string(v.size()));
    if (s.contains("items"))
      for (size_t k = 0; k < v.size(); ++k)
        if (!holds(s["items"], v[k], path + "[" + std::to_string(k) + "]", out)) return false;
  }
  if (s.contains("anyOf")) {
    SchemaViolation first;
    for (size_t k = 0; k < s["anyOf"].size(); ++k) {
      SchemaViolation branch;
      if (holds(s["anyOf"][k], v, path, branch)) return true;
      if (k == 0) first = branch;
    }
    return fail(first.path, first.message + " (nor any other allowed form)");
  }
  return true;
}

}  // namespace coordkit::app
