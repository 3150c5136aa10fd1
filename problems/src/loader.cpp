#include "coordkit/problems/loader.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "coordkit/problems/parse.hpp"
#include "cost_terms.hpp"
#include "dynamics_library.hpp"
#include "op_eval.hpp"

namespace coordkit::problems {

namespace {

// The parser's events counted, with the first two documents' starts: more events than the text
// can hold means the parser is looping.
class DocumentScan final : public YAML::EventHandler {
 public:
  struct Runaway {};
  explicit DocumentScan(size_t limit) : limit_(limit) {}
  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents == 2) second = m;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { tick(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { tick(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    tick(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    tick(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    tick(m);
  }
  void OnMapEnd() override {}

  int documents = 0;
  YAML::Mark second, last;

 private:
  void tick(const YAML::Mark& m) {
    last = m;
    if (++events_ > limit_) throw Runaway{};
  }
  size_t limit_, events_ = 0;
};

class Loader {
 public:
  Loader(std::string text, std::string file, LoadOptions options = {})
      : text_(std::move(text)), file_(std::move(file)), options_(std::move(options)) {
    std::istringstream is(text_);
    for (std::string line; std::getline(is, line);) lines_.push_back(line);
  }

  Game load() {
    const YAML::Node root = parse();
    if (!root.IsDefined() || root.IsNull())
      throw error_at(root, "the file is empty: expected a mapping with 'agents' and an objective");
    expect_map(root, "the problem (a mapping)");
    if (root["kind"] && scalar(root["kind"], "a kind") != "game")
      throw error_at(root["kind"], "this is not a game (kind: " + root["kind"].Scalar() +
                                       "): a kind: mcp file is solved with `coordkit solve`");
    check_keys(root, {"kind", "name", "horizon", "formulation", "parameters", "data", "types",
                      "agents", "objective", "objectives", "constraints", "collisions", "obstacles",
                      "links", "analysis", "start", "starts", "solutions"});
    Game g;
    g.source_file = file_;
    if (root["name"]) g.name = scalar(root["name"], "a name (string)");
    g.horizon = root["horizon"] ? integer(root["horizon"], "the horizon T (an integer >= 1)") : 1;
    if (g.horizon < 1) throw error_at(root["horizon"], "expected the horizon T to be at least 1");
    if (g.horizon > kMaxHorizon)
      throw error_at(root["horizon"], "a horizon of " + std::to_string(g.horizon) +
                                          " stages: at most " + std::to_string(kMaxHorizon) +
                                          " are supported");
    if (options_.horizon) {
      if (*options_.horizon < 1 || *options_.horizon > kMaxHorizon)
        throw InputError(SourceLocation::named("--horizon"), -1,
                         "the horizon must be from 1 to " + std::to_string(kMaxHorizon) + ", got " +
                             std::to_string(*options_.horizon));
      g.horizon_overridden = *options_.horizon != g.horizon;
      g.horizon = *options_.horizon;
    }
    horizon_ = g.horizon;
    if (root["formulation"]) {
      const auto f = formulation_from_string(scalar(root["formulation"], "a formulation"));
      if (!f) throw error_at(root["formulation"], "expected 'substituted' or 'constrained'");
      g.formulation = *f;
    }
    load_parameters(root["parameters"], g);
    if (root["data"]) load_data(root["data"], g);
    if (root["types"]) load_types(root["types"]);
    if (!root["agents"]) throw error_at(root, "missing key 'agents' (a list of agents)");
    load_agents(root["agents"], g);
    if (root["objective"] && root["objectives"])
      throw error_at(root["objectives"],
                     "give either 'objective' (team) or 'objectives' (one per agent), not both");
    if (root["objective"]) {
      if (!weighted_.empty())
        throw error_at(weighted_.front(),
                       "an agent's weight applies to a general-sum game ('objectives'); a team "
                       "game has one objective");
      g.objectives.resize(1);
      load_terms(root["objective"], g.objectives[0], "team objective", g);
    } else if (root["objectives"]) {
      load_agent_objectives(root["objectives"], g);
    } else {
      throw error_at(root,
                     "missing key 'objective' (team objective) or 'objectives' (one per agent)");
    }
    if (root["constraints"]) load_constraints(root["constraints"], g);
    if (root["collisions"]) load_collisions(root["collisions"], g);
    if (root["obstacles"]) load_obstacles(root["obstacles"], g);
    if (root["links"]) load_links(root["links"], g);
    if (root["analysis"]) load_analysis(root["analysis"], g.analysis);
    load_points(root, g.starts, g.solutions);
    substitute_agent_parameters(g);
    g.validate();
    return g;
  }

  McpModel load_mcp() {
    YAML::Node root = parse();
    expect_map(root, "the problem (a mapping)");
    check_keys(root, {"kind", "name", "parameters", "variables", "analysis", "start", "starts",
                      "solutions"});
    if (!root["kind"] || scalar(root["kind"], "a kind") != "mcp")
      throw error_at(root, "expected 'kind: mcp'");
    McpModel m;
    m.source_file = file_;
    if (root["name"]) m.name = scalar(root["name"], "a name (string)");
    {
      Game g;
      load_parameters(root["parameters"], g);
      m.parameters = g.parameters;
    }
    if (!root["variables"])
      throw error_at(root, "missing key 'variables' (a mapping of names to {lower, upper, F})");
    expect_map(root["variables"], "a mapping of variable names to {lower, upper, F}");
    for (const auto& kv : root["variables"]) {
      McpVariable v;
      v.name = scalar(kv.first, "a variable name");
      expect_map(kv.second, "a variable (a mapping with F and optionally lower, upper)");
      check_keys(kv.second, {"lower", "upper", "F"});
      if (!kv.second["F"])
        throw error_at(kv.second, "missing key 'F' (the function of " + v.name + ")");
      v.bounds = bounds(kv.second, v.name);
      v.function = expression(kv.second["F"], "F of " + v.name, v.where);
      for (const auto& other : m.variables)
        if (other.name == v.name) throw error_at(kv.first, "duplicate variable '" + v.name + "'");
      m.variables.push_back(std::move(v));
    }
    if (root["analysis"]) load_analysis(root["analysis"], m.analysis);
    load_points(root, m.starts, m.solutions);
    return m;
  }

  std::string kind() {
    YAML::Node root = parse();
    if (root.IsMap() && root["kind"]) return scalar(root["kind"], "a kind");
    return "game";
  }

 private:
  NamedPoint named_point(const YAML::Node& n, const std::string& what) const {
    expect_map(n, what + " (a mapping of variable names to values)");
    NamedPoint p;
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "a variable name");
      if (std::find(p.names.begin(), p.names.end(), name) != p.names.end())
        throw error_at(kv.first, "duplicate variable '" + name + "' in " + what);
      // A list: waypoints of a series (a label without its stage), spread over its stages.
      std::vector<double> series;
      if (kv.second.IsSequence()) {
        if (kv.second.size() == 0) throw error_at(kv.second, "an empty list of values for " + name);
        for (const auto& item : kv.second) {
          series.push_back(constant(item, "a value in the list for " + name));
          if (!std::isfinite(series.back()))
            throw error_at(item, "a value for " + name + " must be finite");
        }
        const double first = series.front();  // before the move: arguments are unordered
        p.add(name, first, std::move(series), where(kv.first, what + ": " + name));
        continue;
      }
      const double value = constant(kv.second, "a value for " + name);
      if (!std::isfinite(value))
        throw error_at(kv.second, "a value for " + name + " must be finite");
      p.add(name, value, {}, where(kv.first, what + ": " + name));
    }
    return p;
  }
  void load_points(const YAML::Node& root, std::vector<NamedPoint>& starts,
                   std::vector<NamedPoint>& solutions) const {
    if (root["start"] && root["starts"])
      throw error_at(root["starts"],
                     "both 'start' and 'starts': give one start as 'start:' or several by name "
                     "in 'starts:'");
    if (root["start"]) {
      starts.push_back(named_point(root["start"], "the start"));
      starts.back().name = "standard";
    }
    if (root["starts"]) {
      expect_map(root["starts"], "a mapping of start names to points");
      for (const auto& kv : root["starts"]) {
        const std::string name = scalar(kv.first, "a start name");
        // Not a word --start reads otherwise (standard, none, NAME=V,..., REPORT.json[:K]).
        if (name.empty() || name.find_first_of("=, :") != std::string::npos || name == "standard" ||
            name == "none" || name.find(".json") != std::string::npos)
          throw error_at(kv.first,
                         "a start name must be non-empty, without '=', ',', ':' or spaces, and "
                         "not 'standard', 'none' or a .json file name (--start reads those)");
        for (const auto& other : starts)
          if (other.name == name) throw error_at(kv.first, "duplicate start '" + name + "'");
        starts.push_back(named_point(kv.second, "start " + name));
        starts.back().name = name;
      }
    }
    if (!root["solutions"]) return;
    expect_seq(root["solutions"], "a list of known solutions");
    int k = 0;
    for (const auto& item : root["solutions"])
      solutions.push_back(named_point(item, "known solution " + std::to_string(++k)));
  }

  // The file's one YAML document; a second one ('---') would be ignored silently otherwise.
  YAML::Node parse() const {
    // A problem file is text: a NUL byte (a binary file, a truncated copy) is named where it is
    // (yaml-cpp reported it as an unknown escape character on the next line).
    if (const size_t nul = text_.find('\0'); nul != std::string::npos) {
      const size_t line_start = text_.rfind('\n', nul);
      const int line = 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + nul, '\n'));
      const int column =
          static_cast<int>(nul - (line_start == std::string::npos ? 0 : line_start + 1)) + 1;
      std::string excerpt = line_text(line);
      std::replace(excerpt.begin(), excerpt.end(), '\0', ' ');
      throw InputError(file_, line, column, excerpt,
                       "a NUL byte: a problem file is text (a binary or truncated file?)");
    }
    // A bounded scan first: yaml-cpp 0.7's LoadAll can loop without end (allocating until the
    // machine runs out) on some malformed text after a first document; found by fuzzing.
    DocumentScan scan(4 * text_.size() + 64);
    try {
      std::istringstream in(text_);
      YAML::Parser parser(in);
      while (scan.documents < 2 && parser.HandleNextDocument(scan)) {
      }
    } catch (const YAML::ParserException& e) {
      throw InputError(file_, e.mark.line + 1, e.mark.column + 1, line_text(e.mark.line + 1),
                       "YAML syntax: " + e.msg);
    } catch (const DocumentScan::Runaway&) {
      const YAML::Mark m = scan.last;
      throw InputError(file_, m.line + 1, m.column + 1, line_text(m.line + 1),
                       "YAML syntax: the parser does not get past this point (a malformed flow "
                       "collection, an unbalanced bracket or brace?)");
    }
    if (scan.documents > 1) {
      const YAML::Mark m = scan.second;
      const std::string line = line_text(m.line + 1);
      throw InputError(file_, m.line + 1, m.column + 1, line,
                       line.rfind("---", 0) == 0
                           ? "a second YAML document: a problem file holds one (remove the '---' "
                             "line that starts another)"
                           : "the YAML document ends before this point and what follows is not "
                             "part of it (a stray ',', ']' or '}' at the start of a line?)");
    }
    try {
      return YAML::Load(text_);
    } catch (const YAML::ParserException& e) {
      throw InputError(file_, e.mark.line + 1, e.mark.column + 1, line_text(e.mark.line + 1),
                       "YAML syntax: " + e.msg);
    }
  }

  std::string line_text(int line) const {
    return line >= 1 && static_cast<size_t>(line) <= lines_.size()
               ? lines_[static_cast<size_t>(line) - 1]
               : "";
  }
  SourceLocation where(const YAML::Node& n, const std::string& what,
                       const std::string& text = "") const {
    SourceLocation w;
    w.file = file_;
    const YAML::Mark m = n.Mark();
    w.line = m.line >= 0 ? m.line + 1 : 1;
    w.column = m.column >= 0 ? m.column + 1 : 1;
    w.line_text = line_text(w.line);
    // The mark of a quoted scalar points at the quote; expression offsets start after it.
    if (!text.empty() && static_cast<size_t>(w.column - 1) < w.line_text.size()) {
      const char q = w.line_text[static_cast<size_t>(w.column - 1)];
      if (q == '"' || q == '\'') ++w.column;
    }
    w.what = what;
    w.text = text;
    return w;
  }
  InputError error_at(const YAML::Node& n, const std::string& msg) const {
    return InputError(where(n, ""), -1, msg);
  }

  static const char* type_name(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Map:
        return "a mapping";
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Scalar:
        return "a scalar";
      case YAML::NodeType::Null:
        return "nothing (null)";
      default:
        return "nothing";
    }
  }
  void expect_map(const YAML::Node& n, const std::string& what) const {
    if (!n.IsMap()) throw error_at(n, std::string("expected ") + what + ", got " + type_name(n));
  }
  void expect_seq(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence())
      throw error_at(n, std::string("expected ") + what + ", got " + type_name(n));
  }
  void check_keys(const YAML::Node& map, std::initializer_list<const char*> allowed) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) throw error_at(kv.first, "expected a key (a name)");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) throw error_at(kv.first, "duplicate key '" + key + "'");
      bool ok = false;
      std::string list;
      for (const char* a : allowed) {
        ok = ok || key == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!ok) throw error_at(kv.first, "unknown key '" + key + "': expected one of " + list);
    }
  }
  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) throw error_at(n, "expected " + what + ", got " + type_name(n));
    return n.Scalar();
  }
  // An integer in [-limit, limit]: the default keeps it within an int, so that no count, stage
  // or horizon wraps around (4294967297 is not read as 1).
  long long integer(const YAML::Node& n, const std::string& what,
                    long long limit = std::numeric_limits<int>::max()) const {
    const std::string s = scalar(n, what);
    long long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec == std::errc::result_out_of_range ||
        (r.ec == std::errc() && (v > limit || v < -limit)))
      throw error_at(n, "expected " + what + ", got '" + s + "', beyond " + std::to_string(limit));
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
      throw error_at(n, "expected " + what + ", got '" + s + "'");
    return v;
  }
  static bool parse_double(const std::string& s, double& v) {
    if (s == "inf" || s == ".inf" || s == "+inf" || s == "+.inf") return v = kInf, true;
    if (s == "-inf" || s == "-.inf") return v = -kInf, true;
    const char* b = s.c_str();
    char* e = nullptr;
    v = std::strtod(b, &e);
    return e != b && *e == '\0';
  }
  // A number, or an expression of numbers and already-defined parameters.
  double constant(const YAML::Node& n, const std::string& what) const {
    const std::string s = scalar(n, what);
    double v;
    if (parse_double(s, v)) return v;
    const SourceLocation w = where(n, what, s);
    Expr e;
    try {
      e = parse_expression(s);
    } catch (const ExprSyntaxError& err) {
      throw InputError(w, err.offset(), err.what());
    }
    return evaluate_constant(e, w);
  }
  double evaluate_constant(const Expr& e, const SourceLocation& w) const {
    switch (e->kind) {
      case ExprNode::Kind::Number:
        return e->number;
      case ExprNode::Kind::Horizon:
        return horizon_;
      case ExprNode::Kind::Symbol: {
        if (const auto l = locals_.find(e->name); l != locals_.end()) return l->second;
        if (const auto it = params_.find(e->name); it != params_.end()) return it->second;
        if (const auto k = named_constant(e->name)) return *k;
        throw InputError(w, e->pos,
                         "unknown parameter '" + e->name +
                             "' (expected a number or an expression of parameters and T)");
      }
      case ExprNode::Kind::Apply: {
        const double a = evaluate_constant(e->args[0], w);
        const double b = e->args.size() > 1 ? evaluate_constant(e->args[1], w) : 0.0;
        return detail::eval_op(e->op, a, b);
      }
      default:
        throw InputError(w, e->pos, "expected a number or an expression of parameters");
    }
  }
  Expr expression(const YAML::Node& n, const std::string& what, SourceLocation& w) const {
    const std::string s = scalar(n, what + " (an expression)");
    w = where(n, what, s);
    try {
      return parse_expression(s);
    } catch (const ExprSyntaxError& err) {
      throw InputError(w, err.offset(), err.what());
    }
  }

  // Parameters in file order, each an expression of numbers, T and the parameters before it; a
  // command-line override replaces the definition of its parameter.
  void load_parameters(const YAML::Node& n, Game& g) {
    std::set<std::string> overridden;
    for (const auto& [name, text] : options_.parameters)
      if (!overridden.insert(name).second)
        throw InputError(SourceLocation::named("--param " + name + "=" + text), -1,
                         "parameter '" + name + "' is given twice on the command line");
    if (n) expect_map(n, "a mapping of parameter names to numbers or expressions");
    std::set<std::string> defined;
    if (n)
      for (const auto& kv : n) {
        const std::string name = scalar(kv.first, "a parameter name");
        if (params_.count(name)) throw error_at(kv.first, "duplicate parameter '" + name + "'");
        if (name == "t" || name == "T")
          throw error_at(kv.first, "'" + name + "' is reserved for the stage index");
        double v;
        if (overridden.count(name)) {
          v = override_value(name);
        } else {
          v = constant(kv.second, "the value of parameter '" + name + "'");
          if (!std::isfinite(v))
            throw error_at(kv.second, "parameter '" + name + "' is " + std::to_string(v) +
                                          ": expected a finite number");
        }
        params_[name] = v;
        g.parameters.emplace_back(name, v);
      }
    for (const auto& [name, text] : options_.parameters)
      if (!params_.count(name))
        throw InputError(
            SourceLocation::named("--param " + name + "=" + text), -1,
            "unknown parameter '" + name + "'" + (file_.empty() ? std::string() : " in " + file_));
  }
  double override_value(const std::string& name) const {
    const auto it = std::find_if(options_.parameters.begin(), options_.parameters.end(),
                                 [&](const auto& p) { return p.first == name; });
    SourceLocation w = SourceLocation::named("--param " + name + "=" + it->second);
    w.text = it->second;
    w.what = "--param " + name;
    double v;
    if (!parse_double(it->second, v)) {
      Expr e;
      try {
        e = parse_expression(it->second);
      } catch (const ExprSyntaxError& err) {
        throw InputError(w, err.offset(), err.what());
      }
      v = evaluate_constant(e, w);
    }
    if (!std::isfinite(v))
      throw InputError(
          w, -1, "parameter '" + name + "' is " + std::to_string(v) + ": expected a finite number");
    return v;
  }

  // data: {name: [v1, v2, ...]}: per-stage values (stage 1 first), used as name[t].
  void load_data(const YAML::Node& n, Game& g) {
    expect_map(n, "a mapping of data names to lists of values (one per stage)");
    for (const auto& kv : n) {
      StageData d;
      d.name = scalar(kv.first, "a data name");
      d.where = where(kv.first, "data " + d.name);
      if (params_.count(d.name) || d.name == "t" || d.name == "T")
        throw error_at(kv.first, "'" + d.name + "' is already a parameter or a reserved name");
      for (const auto& other : g.data)
        if (other.name == d.name) throw error_at(kv.first, "duplicate data '" + d.name + "'");
      expect_seq(kv.second, "a list of values, one per stage from stage 1");
      if (kv.second.size() == 0) throw error_at(kv.second, "an empty list of values");
      for (const auto& item : kv.second) {
        d.values.push_back(constant(item, "a value of data " + d.name));
        if (!std::isfinite(d.values.back()))
          throw error_at(item, "a value of data " + d.name + " must be finite");
      }
      g.data.push_back(std::move(d));
    }
  }

  // A bound: absent, null (`~`) or `-inf` / `inf` on its own side is infinite; otherwise a finite
  // constant expression.
  double bound(const YAML::Node& n, int side, const std::string& what) const {
    const double infinite = side * std::numeric_limits<double>::infinity();
    if (!n || n.IsNull()) return infinite;
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (side < 0 && (s == "-inf" || s == "-.inf" || s == "-Inf")) return infinite;
      if (side > 0 && (s == "inf" || s == "+inf" || s == ".inf" || s == "Inf")) return infinite;
    }
    const double v = constant(n, what);
    if (std::isnan(v)) throw error_at(n, what + " is not a number");
    if (v == -infinite)
      throw error_at(n, what + " is " + (side < 0 ? "+inf" : "-inf") + ": no value can meet it");
    return v;
  }
  Bounds bounds(const YAML::Node& spec, const std::string& what) const {
    Bounds b;
    b.lower = bound(spec["lower"], -1, "the lower bound of " + what);
    b.upper = bound(spec["upper"], 1, "the upper bound of " + what);
    if (b.lower > b.upper) {
      std::ostringstream os;
      os << "lower bound " << b.lower << " exceeds upper bound " << b.upper << " for " << what;
      throw error_at(spec["lower"], os.str());
    }
    return b;
  }

  // controls: [u, v] | {u: {lower, upper}, v: null} | [{name: u, lower: ...}]
  std::vector<ControlSpec> load_controls(const YAML::Node& n, const std::string& owner) const {
    std::vector<ControlSpec> out;
    auto one = [&](const YAML::Node& name_node, const YAML::Node* spec) {
      ControlSpec c;
      c.name = scalar(name_node, "a control name");
      c.where = where(name_node, "control " + owner + "." + c.name);
      if (spec && spec->IsDefined() && !spec->IsNull()) {
        expect_map(*spec, "a mapping with 'lower' and/or 'upper'");
        check_keys(*spec, {"name", "lower", "upper"});
        c.bounds = bounds(*spec, owner + "." + c.name);
      }
      for (const auto& other : out)
        if (other.name == c.name) throw error_at(name_node, "duplicate control '" + c.name + "'");
      out.push_back(std::move(c));
    };
    if (n.IsSequence()) {
      for (const auto& item : n) {
        if (item.IsMap()) {
          if (!item["name"]) throw error_at(item, "missing key 'name' of the control");
          one(item["name"], &item);
        } else {
          one(item, nullptr);
        }
      }
    } else if (n.IsMap()) {
      for (const auto& kv : n) one(kv.first, &kv.second);
    } else {
      throw error_at(n, std::string("expected a list or mapping of controls, got ") + type_name(n));
    }
    return out;
  }

  // states: {z: {next: "z + u", initial: 0, lower, upper}} | [{name: z, next: ..., ...}]
  // States given by `rate` are named in *rates (their `next` holds the rate until discretised).
  std::vector<StateSpec> load_states(const YAML::Node& n, const std::string& owner,
                                     std::vector<std::string>* rates = nullptr) const {
    std::vector<StateSpec> out;
    auto one = [&](const YAML::Node& name_node, const YAML::Node& spec) {
      StateSpec s;
      s.name = scalar(name_node, "a state name");
      expect_map(spec, "a mapping with 'next' (the dynamics) and 'initial'");
      check_keys(spec, {"name", "next", "rate", "initial", "lower", "upper"});
      if (spec["next"] && spec["rate"])
        throw error_at(spec["rate"], "give 'next' (discrete) or 'rate' (continuous), not both");
      if (!spec["next"] && !spec["rate"])
        throw error_at(spec,
                       "missing key 'next' (the next-state expression) or 'rate' (its time "
                       "derivative) of state " +
                           s.name);
      if (spec["rate"]) {
        s.next = expression(spec["rate"], "rate of " + owner + "." + s.name, s.where_next);
        if (rates) rates->push_back(s.name);
      } else {
        s.next = expression(spec["next"], "dynamics of " + owner + "." + s.name, s.where_next);
      }
      if (spec["initial"]) {
        s.initial = expression(spec["initial"], "initial value of " + owner + "." + s.name,
                               s.where_initial);
      }
      s.bounds = bounds(spec, owner + "." + s.name);
      for (const auto& other : out)
        if (other.name == s.name) throw error_at(name_node, "duplicate state '" + s.name + "'");
      out.push_back(std::move(s));
    };
    if (n.IsSequence()) {
      for (const auto& item : n) {
        expect_map(item, "a state (a mapping with 'name', 'next', 'initial')");
        if (!item["name"]) throw error_at(item, "missing key 'name' of the state");
        one(item["name"], item);
      }
    } else if (n.IsMap()) {
      for (const auto& kv : n) one(kv.first, kv.second);
    } else {
      throw error_at(n, std::string("expected a list or mapping of states, got ") + type_name(n));
    }
    return out;
  }

  // An agent's parameters (`parameters:` of a type or agent): numbers, or vectors written as
  // lists; used as `a.NAME`, `i.NAME` in loops, or `NAME` in the agent's own expressions.
  using AgentParameters = std::map<std::string, std::vector<double>>;
  struct TypeSpec {
    AgentSpec agent;
    AgentParameters parameters;
    std::vector<std::string> vector_parameters;  // entries written as lists
  };

  // A value of `parameters:`: a number or a list of numbers (a vector).
  std::pair<std::vector<double>, bool> parameter_value(const YAML::Node& n,
                                                       const std::string& what) const {
    std::vector<double> v;
    if (n.IsSequence()) {
      if (n.size() == 0) throw error_at(n, "an empty vector for " + what);
      for (const auto& item : n) v.push_back(constant(item, "an entry of " + what));
    } else {
      v.push_back(constant(n, what));
    }
    for (double x : v)
      if (!std::isfinite(x)) throw error_at(n, what + " must be finite");
    return {v, n.IsSequence()};
  }
  void load_agent_parameters(const YAML::Node& n, TypeSpec& t, const std::string& owner) const {
    expect_map(n, "a mapping of the agent's parameter names to numbers or lists");
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "a parameter name");
      if (name == "t" || name == "T") throw error_at(kv.first, "'" + name + "' is reserved");
      if (t.agent.has_variable(name) || t.agent.find_vector(name))
        throw error_at(kv.first, "'" + name + "' is already a variable of " + owner);
      auto [value, is_vector] = parameter_value(kv.second, "parameter " + owner + "." + name);
      t.parameters[name] = std::move(value);
      auto& vp = t.vector_parameters;
      vp.erase(std::remove(vp.begin(), vp.end(), name), vp.end());
      if (is_vector) vp.push_back(name);
    }
  }

  // vectors: {p: [px, py]}
  void load_vectors(const YAML::Node& n, AgentSpec& a, const std::string& owner) const {
    expect_map(n, "a mapping of vector names to lists of the agent's controls or states");
    for (const auto& kv : n) {
      VectorSpec v;
      v.name = scalar(kv.first, "a vector name");
      v.where = where(kv.first, "vector " + owner + "." + v.name);
      if (a.has_variable(v.name) || a.find_vector(v.name))
        throw error_at(kv.first, "'" + v.name + "' is already a variable or vector of " + owner);
      expect_seq(kv.second, "a list of the vector's components (controls or states)");
      if (kv.second.size() == 0) throw error_at(kv.second, "a vector needs components");
      for (const auto& c : kv.second) {
        v.components.push_back(scalar(c, "a control or state name"));
        if (!a.has_variable(v.components.back()))
          throw error_at(c, owner + " has no control or state '" + v.components.back() + "'");
      }
      a.vectors.push_back(std::move(v));
    }
  }

  // bounds: {ax: [-umax, umax], vx: [~, vmax]}: bounds of a model's controls and states.
  void load_bound_overrides(const YAML::Node& n, AgentSpec& a, const std::string& owner) const {
    expect_map(n, "a mapping of control or state names to [lower, upper]");
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "a control or state name");
      if (!kv.second.IsSequence() || kv.second.size() != 2)
        throw error_at(kv.second, "expected [lower, upper] for " + name + " (~ for none)");
      Bounds b{bound(kv.second[0], -1, "the lower bound of " + owner + "." + name),
               bound(kv.second[1], 1, "the upper bound of " + owner + "." + name)};
      if (b.lower > b.upper)
        throw error_at(kv.second, "the lower bound of " + name + " exceeds its upper bound");
      bool found = false;
      for (auto& c : a.controls)
        if (c.name == name) c.bounds = b, found = true;
      for (auto& st : a.states)
        if (st.name == name) st.bounds = b, found = true;
      if (!found) throw error_at(kv.first, owner + " has no control or state '" + name + "'");
    }
  }

  // initial: {px: -2, py: "0.1 * k"}
  void load_initial(const YAML::Node& n, AgentSpec& a, const std::string& owner) const {
    expect_map(n, "a mapping of state names to initial values");
    for (const auto& kv : n) {
      const std::string s = scalar(kv.first, "a state name");
      auto st = std::find_if(a.states.begin(), a.states.end(),
                             [&](const StateSpec& x) { return x.name == s; });
      if (st == a.states.end()) throw error_at(kv.first, owner + " has no state '" + s + "'");
      st->initial = with_locals(
          expression(kv.second, "initial value of " + owner + "." + s, st->where_initial));
    }
  }
  // The loop names bound while an entry loads (an agent's index k) replaced by their values.
  Expr with_locals(const Expr& e) const {
    if (locals_.empty()) return e;
    return rewrite_leaves(e, [&](const ExprNode& x) -> Expr {
      if (x.kind != ExprNode::Kind::Symbol) return nullptr;
      const auto it = locals_.find(x.name);
      return it == locals_.end() ? nullptr : number(it->second);
    });
  }

  // What a type and an inline agent share: a model or controls and states, rates and their
  // discretisation, vectors, bounds, initial values, parameters, radius and position.
  void load_body(const YAML::Node& n, TypeSpec& t, const std::string& owner) const {
    AgentSpec& a = t.agent;
    std::vector<std::string> rates;
    if (n["model"]) {
      const std::string m = scalar(n["model"], "a model name");
      const RobotModel* model = find_robot_model(m);
      if (!model)
        throw error_at(n["model"], "unknown model '" + m + "': expected one of " + model_names());
      if (n["controls"] || n["states"])
        throw error_at(n["model"],
                       "a model defines the controls and states: give their bounds "
                       "in 'bounds' and initial values in 'initial'");
      for (const auto& c : model->controls) a.add_control(c);
      for (const auto& [state, rate] : model->states) {
        StateSpec st;
        st.name = state;
        st.next = parse_expression(rate);
        st.where_next = where(n["model"], "dynamics of " + owner + "." + state + " (" + m + ")");
        a.states.push_back(std::move(st));
        rates.push_back(state);
      }
      for (const auto& [name, components] : model->vectors) a.add_vector(name, components);
      a.position = model->position;
      for (const auto& [name, value] : model->parameters) t.parameters[name] = {value};
    }
    if (n["controls"]) a.controls = load_controls(n["controls"], owner);
    if (n["states"]) a.states = load_states(n["states"], owner, &rates);
    if (!rates.empty()) discretise(n, a, rates, owner);
    if (n["method"] && rates.empty())
      throw error_at(n["method"], "'method' discretises states given by 'rate' (or a model)");
    if (n["vectors"]) load_vectors(n["vectors"], a, owner);
    if (n["bounds"]) load_bound_overrides(n["bounds"], a, owner);
    if (n["initial"]) load_initial(n["initial"], a, owner);
    if (n["parameters"]) load_agent_parameters(n["parameters"], t, owner);
    if (n["radius"]) {
      a.radius = constant(n["radius"], "the radius of " + owner);
      if (!(a.radius >= 0) || !std::isfinite(a.radius))
        throw error_at(n["radius"], "expected a finite radius >= 0");
    }
    if (n["position"]) {
      a.position = scalar(n["position"], "a vector name (the position)");
      if (!a.find_vector(a.position))
        throw error_at(n["position"], owner + " has no vector '" + a.position +
                                          "': define it in 'vectors' (p: [px, py])");
    }
  }

  // Rates become next-state expressions: method euler or rk4 (default) over a stage of dt.
  void discretise(const YAML::Node& n, AgentSpec& a, const std::vector<std::string>& rates,
                  const std::string& owner) const {
    Discretization method = Discretization::RungeKutta4;
    if (n["method"]) {
      const auto m = discretization_from_string(scalar(n["method"], "a method"));
      if (!m) throw error_at(n["method"], "expected 'euler' or 'rk4'");
      method = *m;
    }
    Expr dt;
    SourceLocation dt_where;
    if (n["dt"]) {
      dt = expression(n["dt"], "the stage length dt of " + owner, dt_where);
    } else if (params_.count("dt")) {
      dt = symbol("dt");
    } else {
      throw error_at(n["model"] ? n["model"] : n,
                     "continuous dynamics need the stage length: give 'dt' here or a parameter "
                     "dt");
    }
    std::vector<Expr> f;
    for (const std::string& r : rates)
      for (const auto& st : a.states)
        if (st.name == r) f.push_back(st.next);
    // Every state is integrated together; a state with `next` is held by a zero rate in the
    // intermediate steps only if it has none, so rates and `next` states do not mix.
    if (rates.size() != a.states.size())
      throw error_at(n, "give every state of " + owner + " a 'rate' or every state a 'next'");
    const std::vector<Expr> next = discretize(rates, f, dt, method);
    for (size_t k = 0; k < rates.size(); ++k) a.states[k].next = next[k];
  }

  void load_types(const YAML::Node& n) {
    expect_map(n, "a mapping of agent types");
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "a type name");
      if (types_.count(name)) throw error_at(kv.first, "duplicate type '" + name + "'");
      expect_map(kv.second, "a type (a mapping with 'model' or 'controls' and 'states')");
      check_keys(kv.second, {"model", "controls", "states", "dt", "method", "vectors", "bounds",
                             "initial", "parameters", "radius", "position"});
      TypeSpec t;
      t.agent.type = name;
      load_body(kv.second, t, "type " + name);
      types_[name] = std::move(t);
    }
  }

  void load_agents(const YAML::Node& n, Game& g) {
    expect_seq(n, "a list of agents");
    if (n.size() == 0) throw error_at(n, "expected at least one agent");
    for (const auto& item : n) {
      expect_map(item, "an agent (a mapping with 'name' and 'type' or 'controls'/'states')");
      check_keys(item,
                 {"name", "count", "type", "model", "controls", "states", "dt", "method", "vectors",
                  "bounds", "initial", "parameters", "radius", "position", "weight"});
      if (!item["name"]) throw error_at(item, "missing key 'name' of the agent");
      const std::string base = scalar(item["name"], "an agent name");
      long long count = 0;
      if (item["count"]) {
        const double c = constant(item["count"], "the number of agents (an integer >= 1)");
        if (!(c >= 1) || c != std::floor(c) || c > 100000)
          throw error_at(item["count"], "expected a number of agents from 1 to 100000");
        count = static_cast<long long>(c);
        if (params_.count("k"))
          throw error_at(item["count"],
                         "'k' is the index of the agents of a count: entry, and "
                         "a parameter has that name: rename the parameter");
      }
      for (long long k = count ? 1 : 0; k <= count; ++k) {
        if (count) locals_["k"] = static_cast<double>(k);
        load_agent(item, count ? base + std::to_string(k) : base, g);
      }
      locals_.clear();
    }
  }

  void load_agent(const YAML::Node& item, const std::string& name, Game& g) {
    if (agent_index_.count(name))
      throw error_at(item["name"], "duplicate agent name '" + name + "'");
    TypeSpec t;
    if (item["type"]) {
      const std::string type = scalar(item["type"], "a type name");
      const auto it = types_.find(type);
      if (it == types_.end()) {
        if (!find_robot_model(type))
          throw error_at(item["type"], "unknown agent type '" + type + "' (the built-in models " +
                                           model_names() + " are given as model: NAME)");
        throw error_at(item["type"], "'" + type + "' is a built-in model: write model: " + type +
                                         " (in the agent or in a type)");
      }
      if (item["model"] || item["controls"] || item["states"] || item["dt"] || item["method"])
        throw error_at(item,
                       "an agent of a type takes its model, controls and states from the "
                       "type");
      t = it->second;
    }
    const std::string owner = "agent " + name;
    load_body(item, t, owner);
    AgentSpec a = std::move(t.agent);
    a.name = name;
    for (auto& st : a.states) {  // an inline agent's own states may use its index k
      if (st.next) st.next = with_locals(st.next);
      if (st.initial) st.initial = with_locals(st.initial);
    }
    a.where = where(item["name"], "agent " + a.name);
    if (item["weight"]) {
      a.weight = constant(item["weight"], "the agent's weight in the team objective");
      if (!(a.weight > 0) || !std::isfinite(a.weight))
        throw error_at(item["weight"], "expected a finite weight > 0 in the team objective");
      weighted_.push_back(item["weight"]);
    }
    for (const auto& st : a.states)
      if (!st.initial)
        throw error_at(item["name"],
                       "state " + a.name + "." + st.name +
                           " has no initial value: give 'initial' in its type or in the agent");
    for (const auto& [p, value] : t.parameters)
      if (std::isnan(value[0]))
        throw error_at(item["name"], "agent " + a.name + " needs the parameter '" + p +
                                         "' of its model: give it in 'parameters'");
    agent_index_[a.name] = static_cast<int>(g.agents.size());
    for (const auto& c : a.controls) agent_vars_[a.name].insert(c.name);
    for (const auto& st : a.states) agent_vars_[a.name].insert(st.name);
    agent_parameters_.push_back(t.parameters);
    agent_vector_parameters_.push_back(t.vector_parameters);
    g.agents.push_back(std::move(a));
  }

  // An end of a stage range: an integer expression of numbers, parameters and T, kept with T
  // unevaluated (the parameters substituted) so that a horizon override moves it.
  Expr range_end(const YAML::Node& n, const std::string& text, size_t offset) const {
    SourceLocation w = where(n, "stage range", n.Scalar());
    Expr e;
    try {
      e = parse_expression(text);
    } catch (const ExprSyntaxError& err) {
      throw InputError(w, err.offset() + static_cast<int>(offset), err.what());
    }
    return rewrite_leaves(e, [&](const ExprNode& x) -> Expr {
      if (x.kind == ExprNode::Kind::Number || x.kind == ExprNode::Kind::Horizon) return nullptr;
      if (x.kind == ExprNode::Kind::Symbol) {
        if (const auto it = params_.find(x.name); it != params_.end()) return number(it->second);
        if (const auto k = named_constant(x.name)) return number(*k);
      }
      throw InputError(w, x.pos + static_cast<int>(offset),
                       "the ends of a stage range are integer expressions of numbers, "
                       "parameters and T (2..T+1)");
    });
  }

  StageSet stages(const YAML::Node& n) const {
    if (n.IsScalar() && n.Scalar().find("..") != std::string::npos) {
      const std::string& v = n.Scalar();
      const size_t dots = v.find("..");
      StageSet s = StageSet::range(range_end(n, v.substr(0, dots), 0),
                                   range_end(n, v.substr(dots + 2), dots + 2));
      try {
        s.resolve(horizon_);
      } catch (const std::domain_error& e) {
        throw error_at(n, e.what());
      }
      return s;
    }
    if (n.IsSequence()) {
      StageSet s = StageSet::of({});
      for (const auto& item : n)
        s.list.push_back(static_cast<int>(integer(item, "a stage (an integer)")));
      if (s.list.empty()) throw error_at(n, "expected at least one stage in the list");
      return s;
    }
    const std::string v =
        scalar(n, "'controls', 'states', 'final', a range (2..T+1) or a list of stages");
    if (v == "controls") return StageSet::controls();
    if (v == "states") return StageSet::states();
    if (v == "final") return StageSet::final_stage();
    throw error_at(n,
                   "expected 'controls', 'states', 'final', a range (2..T+1) or a list of "
                   "stages, got '" +
                       v + "'");
  }

  void check_stage_list(const YAML::Node& n, const StageSet& s, int horizon) const {
    if (s.kind != StageSet::Kind::List) return;
    for (int t : s.list)
      if (t < 1 || t > horizon + 1)
        throw error_at(n, "stage " + std::to_string(t) + " is outside the horizon: stages are 1.." +
                              std::to_string(horizon + 1));
  }

  // The most instances one loop may make (pairs: all over 448 agents is 10^5). Measured: 10^6
  // shared pair constraints over 1 400 agents took more than 18 GB and 7 minutes to compile (the
  // agents' Lagrangians each see every shared constraint), 10^5 over 447 agents 47 s and 2.6 GB.
  static constexpr double kMaxLoopInstances = 1e5;
  // A loop of a term or constraint: `agents: all | [a, b]` repeats it for each agent as i;
  // `pairs: all | [[a, b], ...]` for each pair of distinct agents as i and j (i before j in
  // agent order for `all`). Without a loop, one instance with nothing bound.
  std::vector<std::vector<std::string>> loop_instances(const YAML::Node& item,
                                                       const Game& g) const {
    if (item["agents"] && item["pairs"])
      throw error_at(item["pairs"], "give 'agents' or 'pairs', not both");
    const YAML::Node loop = item["agents"] ? item["agents"] : item["pairs"];
    if (!loop) return {{}};
    const bool pairs = static_cast<bool>(item["pairs"]);
    for (const char* placeholder : {"i", "j"})
      if (agent_index_.count(placeholder))
        throw error_at(loop, std::string("a loop binds i") + (pairs ? " and j" : "") +
                                 ", and an agent is named '" + placeholder + "': rename it");
    std::vector<std::vector<std::string>> out;
    if (loop.IsScalar() && loop.Scalar() == "all") {
      const double n = static_cast<double>(g.agents.size());
      const double count = pairs ? n * (n - 1) / 2 : n;
      if (count > kMaxLoopInstances)
        throw error_at(loop, std::string(pairs ? "pairs" : "agents") + ": all over " +
                                 std::to_string(g.agents.size()) + " agents makes " +
                                 std::to_string(static_cast<long long>(count)) +
                                 " instances: at most " +
                                 std::to_string(static_cast<long long>(kMaxLoopInstances)));
      for (size_t a = 0; a < g.agents.size(); ++a) {
        if (!pairs) out.push_back({g.agents[a].name});
        for (size_t b = a + 1; pairs && b < g.agents.size(); ++b)
          out.push_back({g.agents[a].name, g.agents[b].name});
      }
      if (out.empty()) throw error_at(loop, "there are no pairs of agents: one agent only");
      return out;
    }
    expect_seq(loop, pairs ? "'all' or a list of pairs [a, b]" : "'all' or a list of agents");
    auto agent = [&](const YAML::Node& x) {
      const std::string name = scalar(x, "an agent name");
      if (!agent_index_.count(name)) throw error_at(x, "unknown agent '" + name + "'");
      return name;
    };
    for (const auto& x : loop) {
      if (!pairs) {
        out.push_back({agent(x)});
        continue;
      }
      if (!x.IsSequence() || x.size() != 2) throw error_at(x, "expected a pair [a, b]");
      out.push_back({agent(x[0]), agent(x[1])});
      if (out.back()[0] == out.back()[1]) throw error_at(x, "a pair of one agent with itself");
    }
    if (out.empty()) throw error_at(loop, "an empty loop");
    return out;
  }
  // `e` with the loop's agents in place of i (and j): i.px -> a.px.
  static Expr bind(const Expr& e, const std::vector<std::string>& agents) {
    if (agents.empty()) return e;
    return rewrite_leaves(e, [&](const ExprNode& x) -> Expr {
      if (x.kind != ExprNode::Kind::Var) return nullptr;
      const int k = x.agent == "i" ? 0 : x.agent == "j" && agents.size() > 1 ? 1 : -1;
      if (k < 0) return nullptr;
      return var(agents[static_cast<size_t>(k)], x.name, x.stage, x.pos);
    });
  }
  static std::string instance_name(const std::string& name,
                                   const std::vector<std::string>& agents) {
    std::string out = name;
    for (const auto& a : agents) out += "/" + a;
    return out;
  }

  // A list of one-line values of a built-in term's key: [a, b] or a scalar.
  std::vector<std::string> texts(const YAML::Node& n, const std::string& what) const {
    std::vector<std::string> out;
    if (n.IsSequence()) {
      for (const auto& x : n) out.push_back(scalar(x, what));
    } else {
      out.push_back(scalar(n, what));
    }
    return out;
  }
  // `term: goal | effort | track | lane | speed` (cost_terms.hpp) for agent `a`.
  Term builtin_term(const YAML::Node& item, const AgentSpec& a, const std::string& what) const {
    CostTermArgs args;
    if (item["weight"]) args.weight = scalar(item["weight"], "a weight (an expression)");
    if (item["target"]) {
      const auto t = texts(item["target"], "a target");
      args.target = item["target"].IsSequence() ? "[" : t[0];
      for (size_t k = 0; item["target"].IsSequence() && k < t.size(); ++k)
        args.target += (k ? ", " : "") + t[k] + (k + 1 == t.size() ? "]" : "");
    }
    if (item["path"]) args.path = texts(item["path"], "a data name");
    if (item["normal"]) args.normal = texts(item["normal"], "a number");
    if (item["centre"]) args.centre = scalar(item["centre"], "the lane's centre");
    if (item["speed"]) args.speed = scalar(item["speed"], "a speed");
    const std::string kind = scalar(item["term"], "a term kind");
    CostTermText text;
    try {
      text = cost_term(kind, args, a);
    } catch (const std::invalid_argument& e) {
      throw error_at(item["term"], e.what());
    }
    Term t;
    t.where = where(item["term"], what + " term '" + kind + "' of " + a.name, text.expression);
    t.where.column = where(item["term"], "").column;
    try {
      t.expr = parse_expression(text.expression);
    } catch (const ExprSyntaxError& err) {
      throw InputError(
          t.where, -1,
          std::string(err.what()) + " (in the term's " + "expression " + text.expression + ")");
    }
    t.stages = text.default_stages;
    return t;
  }

  // `owner`: the agent whose objective this is (-1: the team objective).
  void load_terms(const YAML::Node& n, Objective& o, const std::string& what, const Game& g,
                  int owner = -1) {
    expect_seq(n, "a list of terms (each a mapping with 'expr' and 'over')");
    for (const auto& item : n) {
      expect_map(item, "a term (a mapping with 'expr' and 'over')");
      check_keys(item, {"expr", "term", "over", "name", "agents", "pairs", "weight", "target",
                        "path", "normal", "centre", "speed"});
      if (item["expr"] && item["term"])
        throw error_at(item["term"], "give 'expr' or a built-in 'term', not both");
      if (!item["expr"] && !item["term"])
        throw error_at(item, "missing key 'expr' of the term (or a built-in 'term': " +
                                 std::string(cost_term_kinds()) + ")");
      const auto instances = loop_instances(item, g);
      for (const char* key : {"weight", "target", "path", "normal", "centre", "speed"})
        if (item[key] && !item["term"])
          throw error_at(item[key], std::string("'") + key + "' belongs to a built-in 'term'");
      Term t;
      if (item["term"]) {
        if (item["pairs"])
          throw error_at(item["pairs"], "a built-in term is of one agent: use agents");
        const bool looped = !instances.front().empty();
        if (!looped && owner < 0 && g.agents.size() != 1)
          throw error_at(item["term"],
                         "a built-in term needs its agent: put it in an agent's "
                         "objective or loop with agents: all");
        for (const auto& agents : instances) {
          const size_t a = looped ? static_cast<size_t>(agent_index_.at(agents[0]))
                                  : static_cast<size_t>(owner >= 0 ? owner : 0);
          Term copy = builtin_term(item, g.agents[a], what);
          copy.expr = bind(copy.expr, agents);  // a weight may name i.PARAMETER
          if (item["over"]) copy.stages = stages(item["over"]);
          if (item["over"]) check_stage_list(item["over"], copy.stages, horizon_);
          copy.name = item["name"] ? instance_name(scalar(item["name"], "a term name"), agents)
                                   : instance_name(scalar(item["term"], "a term kind"), agents);
          o.terms.push_back(std::move(copy));
        }
        continue;
      }
      t.expr =
          expression(item["expr"], what + " term " + std::to_string(o.terms.size() + 1), t.where);
      t.stages = item["over"] ? stages(item["over"]) : StageSet::controls();
      if (item["over"]) check_stage_list(item["over"], t.stages, horizon_);
      if (item["name"]) t.name = scalar(item["name"], "a term name");
      for (const auto& agents : instances) {
        Term copy = t;
        copy.expr = bind(t.expr, agents);
        if (!t.name.empty()) copy.name = instance_name(t.name, agents);
        o.terms.push_back(std::move(copy));
      }
    }
  }

  // objectives: {a: [...], b: [...]} and/or each: [...], terms every agent has (bare names are
  // its own variables and parameters).
  void load_agent_objectives(const YAML::Node& n, Game& g) {
    expect_map(n, "a mapping of agent names (or each) to their objectives");
    g.objectives.resize(g.agents.size());
    std::vector<bool> given(g.agents.size(), false);
    for (const auto& kv : n) {
      const std::string a = scalar(kv.first, "an agent name");
      if (a == "each" && !agent_index_.count(a)) {
        for (size_t i = 0; i < g.agents.size(); ++i) {
          given[i] = true;
          load_terms(kv.second, g.objectives[i],
                     "objective of each agent (" + g.agents[i].name + "),", g);
        }
        continue;
      }
      const auto it = agent_index_.find(a);
      if (it == agent_index_.end()) throw error_at(kv.first, "unknown agent '" + a + "'");
      const int i = it->second;
      given[static_cast<size_t>(i)] = true;
      load_terms(kv.second, g.objectives[static_cast<size_t>(i)], "objective of " + a + ",", g, i);
    }
    for (size_t i = 0; i < given.size(); ++i)
      if (!given[i])
        throw error_at(n, "missing the objective of agent '" + g.agents[i].name +
                              "' (or terms for each agent under 'each')");
  }

  void load_constraints(const YAML::Node& n, Game& g) {
    expect_seq(n, "a list of constraints");
    for (const auto& item : n) {
      expect_map(item, "a constraint (a mapping with 'name', 'expr' and 'over')");
      check_keys(item, {"name", "expr", "over", "shared", "owner", "agents", "pairs"});
      if (!item["name"]) throw error_at(item, "missing key 'name' of the constraint");
      if (!item["expr"])
        throw error_at(item, "missing key 'expr' of the constraint (e.g. \"a.x - b.x >= d\")");
      ConstraintSpec c;
      c.name = scalar(item["name"], "a constraint name");
      const std::string s =
          scalar(item["expr"], "a comparison (lhs >= rhs, lhs <= rhs or lhs == rhs)");
      c.where = where(item["expr"], "constraint '" + c.name + "'", s);
      try {
        c.comparison = parse_comparison(s);
      } catch (const ExprSyntaxError& err) {
        throw InputError(c.where, err.offset(), err.what());
      }
      c.stages = item["over"] ? stages(item["over"]) : StageSet::controls();
      if (item["over"]) check_stage_list(item["over"], c.stages, horizon_);
      if (item["shared"] && item["owner"])
        throw error_at(item["owner"], "give 'shared' or 'owner', not both");
      if (item["shared"]) {
        const std::string v = scalar(item["shared"], "true or false");
        if (v == "true") {
          c.sharing = Sharing::Shared;
        } else if (v == "false") {
          throw error_at(item["shared"], "to make a constraint private, give its 'owner' agent");
        } else {
          throw error_at(item["shared"], "expected true or false, got '" + v + "'");
        }
      }
      const auto instances = loop_instances(item, g);
      const bool looped = !instances.front().empty();
      if (item["owner"]) {
        c.owner = scalar(item["owner"], "an agent name");
        const bool placeholder = looped && (c.owner == "i" || (c.owner == "j" && item["pairs"]));
        if (!placeholder && !agent_index_.count(c.owner))
          throw error_at(item["owner"], "unknown agent '" + c.owner + "'");
        c.sharing = Sharing::Private;
      }
      for (const auto& agents : instances) {
        ConstraintSpec copy = c;
        copy.name = instance_name(c.name, agents);
        copy.comparison.lhs = bind(c.comparison.lhs, agents);
        copy.comparison.rhs = bind(c.comparison.rhs, agents);
        if (looped && (c.owner == "i" || c.owner == "j"))
          copy.owner = agents[c.owner == "i" ? 0 : 1];
        if (!constraint_names_.insert(copy.name).second)
          throw error_at(item["name"], "duplicate constraint name '" + copy.name + "'");
        g.constraints.push_back(std::move(copy));
      }
    }
  }

  // The agents of a geometric entry: `agents: all` (default: every agent with a position) or a
  // list.
  std::vector<std::string> entry_agents(const YAML::Node& n, const Game& g) const {
    std::vector<std::string> out;
    if (!n || (n.IsScalar() && n.Scalar() == "all")) {
      for (const auto& a : g.agents)
        if (!a.position.empty()) out.push_back(a.name);
      if (out.empty())
        throw error_at(n ? n : YAML::Node(),
                       "no agent has a position (give agents a model, or "
                       "vectors and position: p)");
      return out;
    }
    expect_seq(n, "'all' or a list of agents");
    for (const auto& x : n) {
      out.push_back(scalar(x, "an agent name"));
      if (!agent_index_.count(out.back())) throw error_at(x, "unknown agent '" + out.back() + "'");
    }
    return out;
  }
  int substeps(const YAML::Node& n) const {
    if (!n) return 1;
    const long long v = integer(n, "a number of substeps (1 to 100)", 100);
    if (v < 1) throw error_at(n, "expected a number of substeps from 1 to 100");
    return static_cast<int>(v);
  }

  // collisions: {pairs: all | [[a, b], ...], over, substeps, name} or a list of them.
  void load_collisions(const YAML::Node& n, Game& g) const {
    if (n.IsSequence()) {
      for (const auto& item : n) load_collisions(item, g);
      return;
    }
    expect_map(n, "a collision entry (a mapping with 'pairs') or a list of them");
    check_keys(n, {"name", "pairs", "over", "substeps"});
    CollisionSpec c;
    if (n["name"]) c.name = scalar(n["name"], "a name");
    c.where = where(n, "collisions '" + c.name + "'");
    if (n["over"]) c.stages = stages(n["over"]);
    if (n["over"]) check_stage_list(n["over"], c.stages, horizon_);
    c.substeps = substeps(n["substeps"]);
    YAML::Node spec;
    spec["pairs"] = n["pairs"] ? n["pairs"] : YAML::Node("all");
    for (const auto& p : loop_instances(n["pairs"] ? n : spec, g)) {
      for (const std::string& a : p)
        if (g.agents[static_cast<size_t>(agent_index_.at(a))].position.empty())
          throw error_at(n["pairs"] ? n["pairs"] : n,
                         "agent '" + a +
                             "' has no position (give it a model, or vectors and "
                             "position: p)");
      c.pairs.emplace_back(p[0], p[1]);
    }
    for (const auto& other : g.collisions)
      if (other.name == c.name)
        throw error_at(n, "a second collision entry named '" + c.name + "': give it another name");
    g.collisions.push_back(std::move(c));
  }

  // links: [{agents: [a, b], cost: 2}, ...]: one entry per pair, cost > 0.
  void load_links(const YAML::Node& n, Game& g) const {
    expect_seq(n, "a list of links, each {agents: [a, b], cost: c}");
    for (const auto& item : n) {
      expect_map(item, "a link (a mapping with 'agents' and 'cost')");
      check_keys(item, {"agents", "cost"});
      const YAML::Node pair = item["agents"];
      if (!pair || !pair.IsSequence() || pair.size() != 2)
        throw error_at(pair ? pair : item, "expected agents: [a, b], a pair of agents");
      LinkSpec l;
      l.a = scalar(pair[0], "an agent name");
      l.b = scalar(pair[1], "an agent name");
      for (const auto& [name, node] : {std::pair{l.a, pair[0]}, std::pair{l.b, pair[1]}})
        if (!agent_index_.count(name)) throw error_at(node, "unknown agent '" + name + "'");
      if (l.a == l.b) throw error_at(pair, "a link of one agent with itself");
      if (!item["cost"]) throw error_at(item, "missing key 'cost' (the link's cost per stage)");
      l.cost = constant(item["cost"], "a link cost");
      if (!(l.cost > 0) || !std::isfinite(l.cost))
        throw error_at(item["cost"], "expected a link cost > 0");
      l.where = where(item, "link " + l.a + "-" + l.b);
      for (const auto& other : g.links)
        if ((other.a == l.a && other.b == l.b) || (other.a == l.b && other.b == l.a))
          throw error_at(item, "a second link between '" + l.a + "' and '" + l.b + "'");
      g.links.push_back(std::move(l));
    }
  }

  std::vector<double> point(const YAML::Node& n, const std::string& what, size_t dim = 0) const {
    if (!n) throw error_at(n, "missing " + what);
    expect_seq(n, what + " (a list of numbers)");
    std::vector<double> v;
    for (const auto& x : n) {
      v.push_back(constant(x, "an entry of " + what));
      if (!std::isfinite(v.back())) throw error_at(x, what + " must be finite");
    }
    if (v.empty() || (dim && v.size() != dim) || v.size() > 3)
      throw error_at(n, what + ": expected " + (dim ? std::to_string(dim) : "2 or 3") +
                            " numbers, got " + std::to_string(v.size()));
    return v;
  }
  double positive(const YAML::Node& n, const std::string& what) const {
    if (!n) throw error_at(n, "missing " + what);
    const double v = constant(n, what);
    if (!(v > 0) || !std::isfinite(v)) throw error_at(n, "expected " + what + " > 0");
    return v;
  }

  // obstacles: [{name, shape: circle | box | polygon | superellipse | half_plane | lane, ...}]
  void load_obstacles(const YAML::Node& n, Game& g) const {
    expect_seq(n, "a list of obstacles");
    for (const auto& item : n) {
      expect_map(item, "an obstacle (a mapping with 'name' and 'shape')");
      if (!item["name"]) throw error_at(item, "missing key 'name' of the obstacle");
      if (!item["shape"]) throw error_at(item, "missing key 'shape' of the obstacle");
      ObstacleSpec o;
      o.name = scalar(item["name"], "an obstacle name");
      o.where = where(item["name"], "obstacle '" + o.name + "'");
      for (const auto& other : g.obstacles)
        if (other.name == o.name)
          throw error_at(item["name"], "duplicate obstacle '" + o.name + "'");
      const std::string shape = scalar(item["shape"], "a shape");
      using S = ObstacleSpec::Shape;
      const std::vector<std::pair<const char*, S>> shapes = {
          {"circle", S::Circle},        {"box", S::Box},
          {"polygon", S::Polygon},      {"superellipse", S::Superellipse},
          {"half_plane", S::HalfPlane}, {"lane", S::Lane}};
      const auto it = std::find_if(shapes.begin(), shapes.end(),
                                   [&](const auto& x) { return shape == x.first; });
      if (it == shapes.end())
        throw error_at(item["shape"], "unknown shape '" + shape +
                                          "': expected circle, box, polygon, superellipse, "
                                          "half_plane or lane");
      o.shape = it->second;
      const std::vector<const char*> common = {"name", "shape", "agents", "over", "substeps"};
      auto keys = [&](std::initializer_list<const char*> own) {
        std::set<std::string> allowed(common.begin(), common.end());
        allowed.insert(own.begin(), own.end());
        for (const auto& kv : item) {
          const std::string key = scalar(kv.first, "a key");
          if (!allowed.count(key)) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            throw error_at(kv.first,
                           "unknown key '" + key + "' of a " + shape + ": expected one of " + list);
          }
        }
      };
      switch (o.shape) {
        case S::Circle:
          keys({"centre", "radius"});
          o.centre = point(item["centre"], "the centre");
          o.radius = positive(item["radius"], "the radius");
          break;
        case S::Box:
          keys({"centre", "size"});
          o.centre = point(item["centre"], "the centre", 2);
          o.size = point(item["size"], "the size [width, height]", 2);
          if (!(o.size[0] > 0 && o.size[1] > 0)) throw error_at(item["size"], "expected sizes > 0");
          break;
        case S::Superellipse:
          keys({"centre", "semi_axes", "exponent"});
          o.centre = point(item["centre"], "the centre", 2);
          o.size = point(item["semi_axes"], "the semi-axes [a, b]", 2);
          if (!(o.size[0] > 0 && o.size[1] > 0))
            throw error_at(item["semi_axes"], "expected semi-axes > 0");
          if (item["exponent"]) {
            o.exponent = constant(item["exponent"], "the exponent");
            if (!(o.exponent >= 2) || o.exponent != std::floor(o.exponent) ||
                std::fmod(o.exponent, 2.0) != 0 || o.exponent > 100)
              throw error_at(item["exponent"],
                             "expected an even integer exponent from 2 to 100 "
                             "(odd or fractional powers are not smooth)");
          }
          break;
        case S::Polygon:
          keys({"vertices"});
          load_polygon(item["vertices"], o);
          break;
        case S::HalfPlane:
        case S::Lane:
          keys(o.shape == S::Lane ? std::initializer_list<const char*>{"normal", "lower", "upper"}
                                  : std::initializer_list<const char*>{"normal", "upper"});
          o.normal = point(item["normal"], "the normal");
          if (std::all_of(o.normal.begin(), o.normal.end(), [](double v) { return v == 0; }))
            throw error_at(item["normal"], "the normal must not be zero");
          if (!item["upper"]) throw error_at(item, "missing key 'upper' (normal . p <= upper)");
          o.upper = constant(item["upper"], "the upper limit");
          if (o.shape == S::Lane) {
            if (!item["lower"]) throw error_at(item, "missing key 'lower' (lower <= normal . p)");
            o.lower = constant(item["lower"], "the lower limit");
            if (!(o.lower < o.upper)) throw error_at(item["lower"], "expected lower < upper");
          }
          break;
      }
      o.agents = entry_agents(item["agents"], g);
      if (item["over"]) o.stages = stages(item["over"]);
      if (item["over"]) check_stage_list(item["over"], o.stages, horizon_);
      o.substeps = substeps(item["substeps"]);
      g.obstacles.push_back(std::move(o));
    }
  }
  // A convex polygon's vertices, made counter-clockwise; a non-convex one is an error.
  void load_polygon(const YAML::Node& n, ObstacleSpec& o) const {
    if (!n) throw error_at(n, "missing key 'vertices' ([[x, y], ...])");
    expect_seq(n, "a list of vertices [[x, y], ...]");
    for (const auto& v : n) o.vertices.push_back(point(v, "a vertex [x, y]", 2));
    if (o.vertices.size() < 3) throw error_at(n, "a polygon needs at least 3 vertices");
    const size_t m = o.vertices.size();
    auto cross = [&](size_t k) {
      const auto& a = o.vertices[k];
      const auto& b = o.vertices[(k + 1) % m];
      const auto& c = o.vertices[(k + 2) % m];
      return (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
    };
    int sign = 0;
    for (size_t k = 0; k < m; ++k) {
      const double c = cross(k);
      const int s = c > 0 ? 1 : c < 0 ? -1 : 0;
      if (s == 0 || (sign && s != sign))
        throw error_at(n, "the polygon is not strictly convex at vertex " +
                              std::to_string((k + 1) % m + 1) +
                              ": split a non-convex obstacle into convex ones");
      sign = s;
    }
    if (sign < 0) std::reverse(o.vertices.begin(), o.vertices.end());
  }

  // scale_overrides: {a.u: 0.5, "b.u[3]": 2}: per-variable scales of the start distribution.
  void load_scale_overrides(const YAML::Node& n, AnalysisSettings& a) const {
    expect_map(n, "a mapping of variables (a.u or a.u[3]) to scales");
    for (const auto& kv : n) {
      const std::string key = scalar(kv.first, "a variable (a.u or a.u[3])");
      Expr e;
      try {
        e = parse_expression(key);
      } catch (const ExprSyntaxError& err) {
        throw InputError(where(kv.first, "scale override", key), err.offset(), err.what());
      }
      const bool absolute =
          e->kind == ExprNode::Kind::Var && e->stage.base == StageRef::Base::Absolute;
      const bool all_stages = e->kind == ExprNode::Kind::Var &&
                              e->stage.base == StageRef::Base::Current && e->stage.offset == 0 &&
                              key.find('[') == std::string::npos;
      if (e->agent.empty() || (!absolute && !all_stages))
        throw error_at(kv.first,
                       "expected a variable as agent.name or agent.name[stage], got '" + key + "'");
      const int ai = agent_index_.count(e->agent) ? agent_index_.at(e->agent) : -1;
      if (ai < 0) throw error_at(kv.first, "unknown agent '" + e->agent + "'");
      if (!agent_vars_.at(e->agent).count(e->name))
        throw error_at(kv.first,
                       "agent '" + e->agent + "' has no control or state named '" + e->name + "'");
      if (absolute && (e->stage.offset < 1 || e->stage.offset > horizon_ + 1))
        throw error_at(kv.first,
                       "stage " + std::to_string(e->stage.offset) + " is outside the horizon");
      const double v = constant(kv.second, "a scale (a number >= 0)");
      if (!(v >= 0)) throw error_at(kv.second, "expected a scale >= 0");
      a.scale_overrides.emplace_back(
          absolute ? e->agent + "." + e->name + "[" + std::to_string(e->stage.offset) + "]"
                   : e->agent + "." + e->name,
          v);
    }
  }

  // Every entry as written (a scalar), with its value as a constant expression where it is one;
  // interval/settings.hpp checks keys, types and ranges. Variable scales are checked here, where
  // the agents are known.
  void load_analysis(const YAML::Node& n, AnalysisSettings& a) const {
    expect_map(n, "a mapping of analysis settings");
    for (const auto& kv : n) {
      const std::string key = scalar(kv.first, "the name of an analysis setting");
      if (key == "scale_overrides") {
        load_scale_overrides(kv.second, a);
        continue;
      }
      if (a.find(key)) throw error_at(kv.first, "duplicate analysis setting '" + key + "'");
      SettingEntry e;
      e.key = key;
      e.text = scalar(kv.second, "a single value for " + key);
      e.key_where = where(kv.first, "");
      e.where = where(kv.second, "");
      try {
        e.number = constant(kv.second, "a value for " + key);
      } catch (const InputError& err) {
        e.number_error = err;
      }
      a.entries.push_back(std::move(e));
    }
  }

  // Agents' parameters into every expression: a.NAME anywhere, NAME in the agent's context
  // (its objective, dynamics, initial values, constraints it owns); vectors as [x, y].
  void substitute_agent_parameters(Game& g) const {
    auto value = [&](int agent, const std::string& name, int pos) -> Expr {
      const auto& params = agent_parameters_[static_cast<size_t>(agent)];
      const auto it = params.find(name);
      if (it == params.end()) return nullptr;
      const auto& vp = agent_vector_parameters_[static_cast<size_t>(agent)];
      if (std::find(vp.begin(), vp.end(), name) == vp.end()) return number(it->second[0], pos);
      std::vector<Expr> parts;
      for (double v : it->second) parts.push_back(number(v, pos));
      return vector(std::move(parts), pos);
    };
    for_each_expression(g, [&](Expr& e, int agent, const SourceLocation&) {
      e = rewrite_leaves(e, [&](const ExprNode& x) -> Expr {
        if (x.kind == ExprNode::Kind::Var && !x.agent.empty()) {
          const auto it = agent_index_.find(x.agent);
          return it == agent_index_.end() ? nullptr : value(it->second, x.name, x.pos);
        }
        if (x.kind != ExprNode::Kind::Symbol || agent < 0) return nullptr;
        const AgentSpec& a = g.agents[static_cast<size_t>(agent)];
        if (a.has_variable(x.name) || a.find_vector(x.name)) return nullptr;
        return value(agent, x.name, x.pos);
      });
    });
  }

  std::string text_, file_;
  LoadOptions options_;
  std::vector<std::string> lines_;
  std::map<std::string, double> params_;
  std::map<std::string, double> locals_;    // names bound while one entry loads (an agent's k)
  std::set<std::string> constraint_names_;  // a search per looped instance was quadratic
  std::map<std::string, TypeSpec> types_;
  std::vector<AgentParameters> agent_parameters_;                  // per agent, in agent order
  std::vector<std::vector<std::string>> agent_vector_parameters_;  // those written as lists
  std::vector<YAML::Node> weighted_;  // the agents' `weight` entries, for errors
  std::map<std::string, int> agent_index_;
  std::map<std::string, std::set<std::string>> agent_vars_;
  int horizon_ = 1;
};

}  // namespace

Game load_game_from_string(const std::string& text, const std::string& name,
                           const LoadOptions& options) {
  Loader loader(text, name, options);
  return loader.load();
}

namespace {
std::string read_file(const std::string& path) {
  if (path.empty())
    throw InputError(SourceLocation::named("problem file ''"), -1, "the name is empty");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "", "cannot open the problem file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

McpModel load_mcp_from_string(const std::string& text, const std::string& name) {
  return Loader(text, name).load_mcp();
}
McpModel load_mcp(const std::string& path) { return load_mcp_from_string(read_file(path), path); }
std::string problem_kind(const std::string& path) { return Loader(read_file(path), path).kind(); }

Game load_game(const std::string& path, const LoadOptions& options) {
  return load_game_from_string(read_file(path), path, options);
}

}  // namespace coordkit::problems
