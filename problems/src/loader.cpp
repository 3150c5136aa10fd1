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
  Loader(std::string text, std::string file) : text_(std::move(text)), file_(std::move(file)) {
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
    check_keys(root, {"kind", "name", "horizon", "formulation", "parameters", "types", "agents",
                      "objective", "objectives", "constraints", "analysis", "start", "starts",
                      "solutions"});
    Game g;
    g.source_file = file_;
    if (root["name"]) g.name = scalar(root["name"], "a name (string)");
    g.horizon = root["horizon"] ? integer(root["horizon"], "the horizon T (an integer >= 1)") : 1;
    if (g.horizon < 1) throw error_at(root["horizon"], "expected the horizon T to be at least 1");
    if (g.horizon > kMaxHorizon)
      throw error_at(root["horizon"], "a horizon of " + std::to_string(g.horizon) +
                                          " stages: at most " + std::to_string(kMaxHorizon) +
                                          " are supported");
    horizon_ = g.horizon;
    if (root["formulation"]) {
      const auto f = formulation_from_string(scalar(root["formulation"], "a formulation"));
      if (!f) throw error_at(root["formulation"], "expected 'substituted' or 'constrained'");
      g.formulation = *f;
    }
    if (root["parameters"]) load_parameters(root["parameters"], g);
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
      load_terms(root["objective"], g.objectives[0], "team objective");
    } else if (root["objectives"]) {
      load_agent_objectives(root["objectives"], g);
    } else {
      throw error_at(root,
                     "missing key 'objective' (team objective) or 'objectives' (one per agent)");
    }
    if (root["constraints"]) load_constraints(root["constraints"], g);
    if (root["analysis"]) load_analysis(root["analysis"], g.analysis);
    load_points(root, g.starts, g.solutions);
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
    if (root["parameters"]) {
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
      case ExprNode::Kind::Symbol: {
        const auto it = params_.find(e->name);
        if (it == params_.end())
          throw InputError(w, e->pos,
                           "unknown parameter '" + e->name +
                               "' (expected a number or an expression of parameters)");
        return it->second;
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

  void load_parameters(const YAML::Node& n, Game& g) {
    expect_map(n, "a mapping of parameter names to numbers");
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "a parameter name");
      if (params_.count(name)) throw error_at(kv.first, "duplicate parameter '" + name + "'");
      if (name == "t" || name == "T")
        throw error_at(kv.first, "'" + name + "' is reserved for the stage index");
      const double v = constant(kv.second, "the value of parameter '" + name + "'");
      if (!std::isfinite(v))
        throw error_at(kv.second, "parameter '" + name + "' is " + std::to_string(v) +
                                      ": expected a finite number");
      params_[name] = v;
      g.parameters.emplace_back(name, v);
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
  std::vector<StateSpec> load_states(const YAML::Node& n, const std::string& owner) const {
    std::vector<StateSpec> out;
    auto one = [&](const YAML::Node& name_node, const YAML::Node& spec) {
      StateSpec s;
      s.name = scalar(name_node, "a state name");
      expect_map(spec, "a mapping with 'next' (the dynamics) and 'initial'");
      check_keys(spec, {"name", "next", "initial", "lower", "upper"});
      if (!spec["next"])
        throw error_at(spec, "missing key 'next' (the next-state expression) of state " + s.name);
      s.next = expression(spec["next"], "dynamics of " + owner + "." + s.name, s.where_next);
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

  void load_types(const YAML::Node& n) {
    expect_map(n, "a mapping of agent types");
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "a type name");
      if (types_.count(name)) throw error_at(kv.first, "duplicate type '" + name + "'");
      expect_map(kv.second, "a type (a mapping with 'controls' and/or 'states')");
      check_keys(kv.second, {"controls", "states"});
      AgentSpec t;
      t.type = name;
      if (kv.second["controls"]) t.controls = load_controls(kv.second["controls"], name);
      if (kv.second["states"]) t.states = load_states(kv.second["states"], name);
      types_[name] = std::move(t);
    }
  }

  void load_agents(const YAML::Node& n, Game& g) {
    expect_seq(n, "a list of agents");
    if (n.size() == 0) throw error_at(n, "expected at least one agent");
    for (const auto& item : n) {
      expect_map(item, "an agent (a mapping with 'name' and 'type' or 'controls'/'states')");
      check_keys(item, {"name", "type", "controls", "states", "initial", "weight"});
      if (!item["name"]) throw error_at(item, "missing key 'name' of the agent");
      AgentSpec a;
      a.name = scalar(item["name"], "an agent name");
      if (agent_index_.count(a.name))
        throw error_at(item["name"], "duplicate agent name '" + a.name + "'");
      if (item["type"]) {
        const std::string type = scalar(item["type"], "a type name");
        const auto it = types_.find(type);
        if (it == types_.end()) throw error_at(item["type"], "unknown agent type '" + type + "'");
        if (item["controls"] || item["states"])
          throw error_at(item, "an agent of a type takes its controls and states from the type");
        const std::string name = a.name;
        a = it->second;
        a.name = name;
      } else {
        if (item["controls"]) a.controls = load_controls(item["controls"], a.name);
        if (item["states"]) a.states = load_states(item["states"], a.name);
      }
      a.where = where(item["name"], "agent " + a.name);
      if (item["weight"]) {
        a.weight = constant(item["weight"], "the agent's weight in the team objective");
        if (!(a.weight > 0) || !std::isfinite(a.weight))
          throw error_at(item["weight"], "expected a finite weight > 0 in the team objective");
        weighted_.push_back(item["weight"]);
      }
      if (item["initial"]) {
        expect_map(item["initial"], "a mapping of state names to initial values");
        for (const auto& kv : item["initial"]) {
          const std::string s = scalar(kv.first, "a state name");
          auto st = std::find_if(a.states.begin(), a.states.end(),
                                 [&](const StateSpec& x) { return x.name == s; });
          if (st == a.states.end())
            throw error_at(kv.first, "agent '" + a.name + "' has no state '" + s + "'");
          st->initial =
              expression(kv.second, "initial value of " + a.name + "." + s, st->where_initial);
        }
      }
      for (const auto& st : a.states)
        if (!st.initial)
          throw error_at(item["name"],
                         "state " + a.name + "." + st.name +
                             " has no initial value: give 'initial' in its type or in the agent");
      agent_index_[a.name] = static_cast<int>(g.agents.size());
      for (const auto& c : a.controls) agent_vars_[a.name].insert(c.name);
      for (const auto& st : a.states) agent_vars_[a.name].insert(st.name);
      g.agents.push_back(std::move(a));
    }
  }

  StageSet stages(const YAML::Node& n) const {
    if (n.IsSequence()) {
      StageSet s = StageSet::of({});
      for (const auto& item : n)
        s.list.push_back(static_cast<int>(integer(item, "a stage (an integer)")));
      if (s.list.empty()) throw error_at(n, "expected at least one stage in the list");
      return s;
    }
    const std::string v = scalar(n, "'controls', 'states', 'final' or a list of stages");
    if (v == "controls") return StageSet::controls();
    if (v == "states") return StageSet::states();
    if (v == "final") return StageSet::final_stage();
    throw error_at(n,
                   "expected 'controls', 'states', 'final' or a list of stages, got '" + v + "'");
  }

  void check_stage_list(const YAML::Node& n, const StageSet& s, int horizon) const {
    if (s.kind != StageSet::Kind::List) return;
    for (int t : s.list)
      if (t < 1 || t > horizon + 1)
        throw error_at(n, "stage " + std::to_string(t) + " is outside the horizon: stages are 1.." +
                              std::to_string(horizon + 1));
  }

  void load_terms(const YAML::Node& n, Objective& o, const std::string& what) {
    expect_seq(n, "a list of terms (each a mapping with 'expr' and 'over')");
    for (const auto& item : n) {
      expect_map(item, "a term (a mapping with 'expr' and 'over')");
      check_keys(item, {"expr", "over", "name"});
      if (!item["expr"]) throw error_at(item, "missing key 'expr' of the term");
      Term t;
      t.expr =
          expression(item["expr"], what + " term " + std::to_string(o.terms.size() + 1), t.where);
      t.stages = item["over"] ? stages(item["over"]) : StageSet::controls();
      if (item["over"]) check_stage_list(item["over"], t.stages, horizon_);
      if (item["name"]) t.name = scalar(item["name"], "a term name");
      o.terms.push_back(std::move(t));
    }
  }

  void load_agent_objectives(const YAML::Node& n, Game& g) {
    expect_map(n, "a mapping of agent names to their objectives");
    g.objectives.resize(g.agents.size());
    std::vector<bool> given(g.agents.size(), false);
    for (const auto& kv : n) {
      const std::string a = scalar(kv.first, "an agent name");
      const auto it = agent_index_.find(a);
      if (it == agent_index_.end()) throw error_at(kv.first, "unknown agent '" + a + "'");
      const int i = it->second;
      given[static_cast<size_t>(i)] = true;
      load_terms(kv.second, g.objectives[static_cast<size_t>(i)], "objective of " + a + ",");
    }
    for (size_t i = 0; i < given.size(); ++i)
      if (!given[i]) throw error_at(n, "missing the objective of agent '" + g.agents[i].name + "'");
  }

  void load_constraints(const YAML::Node& n, Game& g) {
    expect_seq(n, "a list of constraints");
    for (const auto& item : n) {
      expect_map(item, "a constraint (a mapping with 'name', 'expr' and 'over')");
      check_keys(item, {"name", "expr", "over", "shared", "owner"});
      if (!item["name"]) throw error_at(item, "missing key 'name' of the constraint");
      if (!item["expr"])
        throw error_at(item, "missing key 'expr' of the constraint (e.g. \"a.x - b.x >= d\")");
      ConstraintSpec c;
      c.name = scalar(item["name"], "a constraint name");
      for (const auto& other : g.constraints)
        if (other.name == c.name)
          throw error_at(item["name"], "duplicate constraint name '" + c.name + "'");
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
      if (item["owner"]) {
        c.owner = scalar(item["owner"], "an agent name");
        if (!agent_index_.count(c.owner))
          throw error_at(item["owner"], "unknown agent '" + c.owner + "'");
        c.sharing = Sharing::Private;
      }
      g.constraints.push_back(std::move(c));
    }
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

  std::string text_, file_;
  std::vector<std::string> lines_;
  std::map<std::string, double> params_;
  std::map<std::string, AgentSpec> types_;
  std::vector<YAML::Node> weighted_;  // the agents' `weight` entries, for errors
  std::map<std::string, int> agent_index_;
  std::map<std::string, std::set<std::string>> agent_vars_;
  int horizon_ = 1;
};

}  // namespace

Game load_game_from_string(const std::string& text, const std::string& name) {
  Loader loader(text, name);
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

Game load_game(const std::string& path) { return load_game_from_string(read_file(path), path); }

}  // namespace coordkit::problems
