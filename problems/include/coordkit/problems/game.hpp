#pragma once
// The symbolic game model: agents with per-stage controls and states, dynamics, objectives,
// constraints and bounds over a horizon T. Built in C++ (this header and builder.hpp) or by the
// YAML loader (loader.hpp); turned into numbers by compile() (compiled_game.hpp).
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coordkit/problems/expr.hpp"
#include "coordkit/problems/input_error.hpp"
#include "coordkit/problems/parse.hpp"

namespace coordkit::problems {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Bounds {
  double lower = -kInf;
  double upper = kInf;
};

struct ControlSpec {
  std::string name;
  Bounds bounds;
  SourceLocation where;
};

struct StateSpec {
  std::string name;
  Expr next;     // next-state expression, evaluated at stage t in the agent's context
  Expr initial;  // value at stage 1 (numbers and parameters only)
  Bounds bounds;
  SourceLocation where_next, where_initial;
};

// A vector of an agent's variables, by name: `p` for (px, py). In expressions `a.p` (or `p` in
// the agent's context) stands for the vector of its components at that stage, for norm(),
// sq_norm(), dot() and elementwise + - and scalar * / (docs/problem-format.md, "Vectors").
struct VectorSpec {
  std::string name;
  std::vector<std::string> components;  // controls or states of the agent
  SourceLocation where;
};

struct AgentSpec {
  std::string name;
  std::string type;  // the agent type it was made from ("" when defined inline)
  std::vector<ControlSpec> controls;
  std::vector<StateSpec> states;
  std::vector<VectorSpec> vectors;
  // The agent's body for collision primitives: its position vector and radius (0: none).
  std::string position;  // a vector name; "" when the agent has none
  double radius = 0.0;
  // w_i in the team objective sum_i w_i f_i of a general-sum game (its first- and second-order
  // tests of coordination); a team game has one objective and no weights.
  double weight = 1.0;
  SourceLocation where;

  AgentSpec& add_control(std::string control, Bounds b = {});
  AgentSpec& add_state(std::string state, Expr next, Expr initial, Bounds b = {});
  AgentSpec& add_vector(std::string vector_name, std::vector<std::string> components);
  const VectorSpec* find_vector(const std::string& v) const;  // nullptr when there is none
  bool has_variable(const std::string& v) const;              // a control or state named v
};

// The stages a term or constraint is summed or imposed over.
struct StageSet {
  enum class Kind { Controls, States, Final, List, Range };
  Kind kind = Kind::Controls;
  std::vector<int> list;  // Kind::List only, 1-based
  Expr first, last;       // Kind::Range only: integer expressions of numbers and T (2..T+1)

  static StageSet controls() { return {Kind::Controls, {}, {}, {}}; }
  static StageSet states() { return {Kind::States, {}, {}, {}}; }
  static StageSet final_stage() { return {Kind::Final, {}, {}, {}}; }
  static StageSet of(std::vector<int> stages) { return {Kind::List, std::move(stages), {}, {}}; }
  static StageSet range(Expr first, Expr last) { return {Kind::Range, {}, first, last}; }
  // The stages at horizon T; a range whose ends are not integers in 1..T+1 with first <= last
  // throws std::domain_error saying why.
  std::vector<int> resolve(int horizon) const;
  std::string to_string() const;
};

struct Term {
  Expr expr;
  StageSet stages;
  SourceLocation where;
  std::string name;  // optional, for reports
};

struct Objective {
  std::vector<Term> terms;
};

enum class Sharing {
  Auto,     // private when it involves one agent's variables only, shared otherwise
  Shared,   // one multiplier for all agents
  Private,  // private to `owner`
};

struct ConstraintSpec {
  std::string name;
  Comparison comparison;
  StageSet stages;
  Sharing sharing = Sharing::Auto;
  std::string owner;  // Sharing::Private only
  SourceLocation where;
};

enum class Formulation {
  Substituted,  // states eliminated through the dynamics; decision variables are the controls
  Constrained,  // states are variables; dynamics are private equality constraints
};
const char* to_string(Formulation f);
std::optional<Formulation> formulation_from_string(const std::string& s);

// A point written by name in a problem file (a start, or an entry of `solutions:`): values by
// variable label ("p1.x", "a.ax[3]"; multipliers "y.LABEL"), each with where it was written.
// A name may also be a series, a label without its stage ("a.px" for a.px[2], ..., a.px[T+1]):
// one value for every stage, or a list of values (`waypoints`) spread over the series' stages
// by linear interpolation, the first at its first stage and the last at its last (a straight
// line from two, a path through more; a coarser horizon's series resampled).
// "a.px[12]" -> ("a.px", 12); a label without a stage -> ("", 0).
std::pair<std::string, int> split_stage(const std::string& label);

struct NamedPoint {
  std::string name;  // of a start: its key in `starts:`, or "standard" for `start:`
  std::vector<std::string> names;
  std::vector<double> values;                  // the value of a name without waypoints
  std::vector<std::vector<double>> waypoints;  // per name: empty, or the series' values in order
  std::vector<SourceLocation> where;
  // The point over `labels`: `fill` where the point gives no value; a name that is neither a
  // label nor a series of labels is an InputError at the place it was written, and so are
  // waypoints given for one variable.
  std::vector<double> over(const std::vector<std::string>& labels, std::vector<double> fill) const;
  // Adds an entry (waypoints empty: one value).
  void add(std::string label, double value, std::vector<double> series, SourceLocation at);
};

// The longest horizon a problem may have: beyond it the unrolled graph alone would take more
// memory than a machine has (a horizon of 2e9 used to run until killed).
inline constexpr int kMaxHorizon = 1000000;
// The most decision variables (controls at every stage, and states in the constrained form) a
// problem may unroll to; checked from the counts before anything is instantiated.
inline constexpr long long kMaxDecisionVariables = 10000000;

// One `key: value` of a problem file's analysis section as written. The loader keeps them;
// interval/settings.hpp (one table of every setting: type, range, default, CLI option, report
// place) checks and applies them, with errors at these locations.
struct SettingEntry {
  std::string key;
  std::string text;                        // the scalar as written
  std::optional<double> number;            // its value as a constant expression of the parameters
  std::optional<InputError> number_error;  // why it is none (an unknown name, a syntax error)
  SourceLocation key_where, where;         // of the key and of the value
};

struct AnalysisSettings {
  std::vector<SettingEntry> entries;                            // in file order
  std::vector<std::pair<std::string, double>> scale_overrides;  // "a.u" or "a.u[3]" -> scale
  const SettingEntry* find(const std::string& key) const {
    for (const auto& e : entries)
      if (e.key == key) return &e;
    return nullptr;
  }
};

// Per-stage data (`data:` in a problem file): a reference path, a time-varying weight. In
// expressions `name[t]`, `name[t+1]`, `name[3]`, or `name` for name[t]; values[k] is stage k + 1.
struct StageData {
  std::string name;
  std::vector<double> values;
  SourceLocation where;
};

// Agents kept apart (`collisions:`): for every pair, the distance between their positions (an
// agent's `position` vector) at least the sum of their radii at every stage of `stages`, and with
// substeps > 1 also at substeps - 1 evenly spaced points of the straight segment between
// consecutive samples. compile() lowers it into shared constraints NAME/a/b (geometry.hpp).
struct CollisionSpec {
  std::string name = "collision";
  std::vector<std::pair<std::string, std::string>> pairs;
  StageSet stages = StageSet::states();
  int substeps = 1;
  SourceLocation where;
};

// The cost of a communication link between two agents (`links:`): what keeping it open costs per
// stage in the coordination problem over coalitions (interval/coordinated_equilibria.hpp).
struct LinkSpec {
  std::string a, b;
  double cost = 1.0;
  SourceLocation where;
};

// A static obstacle or boundary (`obstacles:`), kept clear by the listed agents' bodies.
struct ObstacleSpec {
  enum class Shape { Circle, Box, Polygon, Superellipse, HalfPlane, Lane };
  std::string name;
  Shape shape = Shape::Circle;
  std::vector<double> centre;                 // circle (a sphere in 3-D), box, superellipse
  double radius = 0.0;                        // circle
  std::vector<double> size;                   // box: widths; superellipse: semi-axes
  double exponent = 4.0;                      // superellipse: an even integer >= 2
  std::vector<std::vector<double>> vertices;  // polygon: convex, counter-clockwise
  std::vector<double> normal;                 // half_plane: stay where normal . p <= upper;
  double lower = 0.0, upper = 0.0;            // lane: lower <= normal . p <= upper
  std::vector<std::string> agents;            // the agents that avoid it
  StageSet stages = StageSet::states();
  int substeps = 1;
  SourceLocation where;
};
const char* to_string(ObstacleSpec::Shape s);

class Game {
 public:
  std::string name;
  int horizon = 1;
  bool horizon_overridden = false;  // the horizon is not the file's (LoadOptions::horizon)
  Formulation formulation = Formulation::Substituted;
  std::vector<std::pair<std::string, double>> parameters;
  std::vector<AgentSpec> agents;
  // One objective: the team objective (common interest). One per agent, in agent order:
  // a general-sum game.
  std::vector<Objective> objectives;
  std::vector<ConstraintSpec> constraints;
  std::vector<StageData> data;
  std::vector<CollisionSpec> collisions;
  std::vector<ObstacleSpec> obstacles;
  std::vector<LinkSpec> links;
  AnalysisSettings analysis;
  // The problem's standard starting points: `start:` (named "standard") or `starts:` (by name).
  std::vector<NamedPoint> starts;
  std::vector<NamedPoint> solutions;  // known solutions (`solutions:`), checked by coordkit solve
  std::string source_file;            // the problem file, when loaded from one

  Game& set_parameter(const std::string& name, double value);
  AgentSpec& add_agent(std::string agent_name, std::string type = "");
  // Adds a term to the team objective (creating it).
  Game& add_team_term(Expr expr, StageSet stages = StageSet::controls());
  // Adds a term to agent `agent`'s own objective (making the game general-sum).
  Game& add_agent_term(const std::string& agent, Expr expr, StageSet stages = StageSet::controls());
  Game& add_constraint(std::string constraint_name, Comparison c,
                       StageSet stages = StageSet::controls(), Sharing sharing = Sharing::Auto,
                       std::string owner = "");

  bool is_team_game() const { return objectives.size() == 1; }
  int agent_index(const std::string& agent) const;  // -1 when there is none
  std::optional<double> parameter(const std::string& p) const;

  // Structural checks (names, bounds, horizon, objectives, owners); throws InputError.
  // References inside expressions are checked by compile(), which knows every stage.
  void validate() const;
};

// Calls f(expression, agent, where) on every expression of the game with the agent in whose
// context it is read (bare names are that agent's variables; -1: none): an agent's objective
// terms, dynamics and initial values, a constraint with an owner, and, in a game of one agent,
// everything.
void for_each_expression(Game& game,
                         const std::function<void(Expr&, int, const SourceLocation&)>& f);

}  // namespace coordkit::problems
