// The JSON Schema subset behind docs/report.schema.json: each keyword accepts what it should and
// names the path and the rule it breaks otherwise; a keyword outside the subset is refused; and
// the shipped schema accepts a fresh report and rejects its mutations (the CLI tests run the
// readers on them).
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>

#include "json_schema.hpp"
#include "test_support.hpp"

namespace ca = coordkit::app;
using nlohmann::json;

namespace {

std::string violation(const ca::JsonSchema& s, const json& doc) {
  const auto v = s.first_violation(doc);
  return v ? v->path + ": " + v->message : "";
}

const ca::JsonSchema& example() {
  static const ca::JsonSchema s(json::parse(R"({
    "$defs": {"stage": {"type": "integer", "minimum": 1}},
    "type": "object",
    "required": ["name", "stages"],
    "additionalProperties": false,
    "properties": {
      "name": {"type": "string"},
      "kind": {"enum": ["control", "state"]},
      "version": {"const": 1},
      "p": {"type": "number", "minimum": 0, "maximum": 1},
      "rate": {"type": ["number", "null"], "exclusiveMinimum": 0},
      "stages": {"type": "array", "items": {"$ref": "#/$defs/stage"}, "minItems": 1, "maxItems": 3},
      "states": {"type": "object", "additionalProperties": {"type": "array", "items": {"type": "number"}}},
      "id": {"anyOf": [{"type": "integer"}, {"type": "string"}]}
    }
  })"));
  return s;
}

}  // namespace

TEST(JsonSchema, EachKeywordAcceptsAndRejects) {
  const auto& s = example();
  const json good = json::parse(R"({"name": "a", "kind": "state", "version": 1, "p": 0.5,
    "rate": null, "stages": [1, 2.0], "states": {"a": [1, 2.5]}, "id": "x"})");
  EXPECT_EQ(violation(s, good), "");
  auto with = [&](const std::string& key, const json& value) {
    json j = good;
    j[key] = value;
    return violation(s, j);
  };
  EXPECT_EQ(with("name", 3), "name: expected string, got an integer");
  EXPECT_EQ(with("kind", "input"), R"(kind: expected one of ["control","state"], got "input")");
  EXPECT_EQ(with("version", 2), "version: expected 1, got 2");
  EXPECT_EQ(with("p", 1.5), "p: expected at most 1, got 1.5");
  EXPECT_EQ(with("p", -0.1), "p: expected at least 0, got -0.1");
  EXPECT_EQ(with("rate", 0), "rate: expected more than 0, got 0");
  EXPECT_EQ(with("stages", json::array()), "stages: expected at least 1 elements, got 0");
  EXPECT_EQ(with("stages", json{1, 2, 3, 4}), "stages: expected at most 3 elements, got 4");
  EXPECT_EQ(with("stages", json{1, 0}), "stages[1]: expected at least 1, got 0");
  EXPECT_EQ(with("stages", json{1, 1.5}), "stages[1]: expected integer, got a number");
  EXPECT_EQ(with("states", json{{"b", {1, "x"}}}), "states.b[1]: expected number, got a string");
  EXPECT_EQ(with("id", true), "id: expected integer, got a boolean (nor any other allowed form)");
  EXPECT_EQ(with("extra", 1), "report: unknown field 'extra'");
  json missing = good;
  missing.erase("stages");
  EXPECT_EQ(violation(s, missing), "report: missing field 'stages'");
  EXPECT_EQ(violation(s, json::array()), "report: expected object, got an array");
}

TEST(JsonSchema, KeywordsOutsideTheSubsetAreRefused) {
  EXPECT_THROW(ca::JsonSchema(json::parse(R"({"type": "string", "pattern": "^a"})")),
               std::invalid_argument);
  EXPECT_THROW(ca::JsonSchema(json::parse(R"({"properties": {"x": {"oneOf": []}}})")),
               std::invalid_argument);
  EXPECT_THROW(ca::JsonSchema(json::parse(R"({"$ref": "#/$defs/none"})")), std::invalid_argument);
}

TEST(JsonSchema, TheShippedReportSchemaIsInTheSubset) {
  std::ifstream in(COORDKIT_REPORT_SCHEMA);
  ASSERT_TRUE(in) << COORDKIT_REPORT_SCHEMA;
  const json schema = json::parse(in);
  EXPECT_NO_THROW(ca::JsonSchema{schema});
  EXPECT_EQ(schema.value("$defs", json::object()).is_object(), true);
}
