#pragma once
// A validator for the subset of JSON Schema that docs/report.schema.json is written in: type
// (one or a list; "integer" is a number without a fraction), properties, required,
// additionalProperties (a flag or a schema), items, minItems, maxItems, enum, const, minimum,
// maximum, exclusiveMinimum, exclusiveMaximum, anyOf and $ref into "#/$defs/". A schema with any
// other keyword is refused when the validator is made, so no rule is silently ignored.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace coordkit::app {

struct SchemaViolation {
  std::string path;     // where in the document: "solutions[3].team_cost" ("report" for the root)
  std::string message;  // what was expected there
};

class JsonSchema {
 public:
  // Throws std::invalid_argument naming the first keyword outside the subset above.
  explicit JsonSchema(nlohmann::json schema);
  // The first place where `document` breaks the schema, in document order; nothing if it holds.
  std::optional<SchemaViolation> first_violation(const nlohmann::json& document) const;

 private:
  void check_keywords(const nlohmann::json& schema, const std::string& where) const;
  const nlohmann::json& resolve(const nlohmann::json& schema) const;
  bool holds(const nlohmann::json& schema, const nlohmann::json& value, const std::string& path,
             SchemaViolation& violation) const;

  nlohmann::json root_;
};

}  // namespace coordkit::app
