#pragma once
// Reading reports back (coordkit verify, coordkit plot): the schema check and the solution's
// variables in problem order, with clear errors naming the report and the field.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace coordkit::app {

class ReportReader {
 public:
  explicit ReportReader(std::string path);
  const nlohmann::json& document() const { return j_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  const nlohmann::json& at(const nlohmann::json& j, const std::string& key,
                           const std::string& where) const;
  template <class T>
  T get(const nlohmann::json& j, const std::string& key, const std::string& where) const {
    const nlohmann::json& v = at(j, key, where);
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      fail(where + "." + key, "has the wrong type");
    }
  }
  // Decision variables of solutions[k] in the order of problem.variables.
  std::vector<double> variables(size_t k) const;
  // Multipliers of solutions[k] in the order of problem.constraints.
  std::vector<double> multipliers(size_t k) const;

 private:
  std::string path_;
  nlohmann::json j_;
};

}  // namespace coordkit::app
