#include "geometry.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::problems {

const char* to_string(ObstacleSpec::Shape s) {
  switch (s) {
    case ObstacleSpec::Shape::Circle:
      return "circle";
    case ObstacleSpec::Shape::Box:
      return "box";
    case ObstacleSpec::Shape::Polygon:
      return "polygon";
    case ObstacleSpec::Shape::Superellipse:
      return "superellipse";
    case ObstacleSpec::Shape::HalfPlane:
      return "half_plane";
    case ObstacleSpec::Shape::Lane:
      return "lane";
  }
  return "?";
}

namespace {

using Vec = std::vector<Expr>;

Expr add(Expr a, Expr b) { return apply(Op::Add, {std::move(a), std::move(b)}); }
Expr sub(Expr a, Expr b) { return apply(Op::Sub, {std::move(a), std::move(b)}); }
Expr mul(Expr a, Expr b) { return apply(Op::Mul, {std::move(a), std::move(b)}); }
Expr num(double v) { return number(v); }

Expr dot(const std::vector<double>& n, const Vec& p) {
  Expr s = mul(num(n[0]), p[0]);
  for (size_t k = 1; k < n.size(); ++k) s = add(s, mul(num(n[k]), p[k]));
  return s;
}
double norm(const std::vector<double>& n) {
  double s = 0;
  for (double v : n) s += v * v;
  return std::sqrt(s);
}

// A box as the polygon of its corners, counter-clockwise.
std::vector<std::vector<double>> box_vertices(const ObstacleSpec& o) {
  const double x = o.centre[0], y = o.centre[1], w = o.size[0] / 2, h = o.size[1] / 2;
  return {{x - w, y - h}, {x + w, y - h}, {x + w, y + h}, {x - w, y + h}};
}
// Outward unit normals n and offsets b of a convex counter-clockwise polygon: inside, n.p <= b.
std::vector<std::pair<std::vector<double>, double>> edges(
    const std::vector<std::vector<double>>& v) {
  std::vector<std::pair<std::vector<double>, double>> out;
  for (size_t k = 0; k < v.size(); ++k) {
    const auto& a = v[k];
    const auto& b = v[(k + 1) % v.size()];
    std::vector<double> n{b[1] - a[1], a[0] - b[0]};
    const double len = norm(n);
    n[0] /= len;
    n[1] /= len;
    out.emplace_back(n, n[0] * a[0] + n[1] * a[1]);
  }
  return out;
}

// The constraints (each `>= 0`) that keep a body of `radius` at p clear of the obstacle.
std::vector<std::pair<std::string, Expr>> obstacle_constraints(const ObstacleSpec& o, double radius,
                                                               const Vec& p) {
  switch (o.shape) {
    case ObstacleSpec::Shape::Circle: {
      Expr s = apply(Op::Sq, {sub(p[0], num(o.centre[0]))});
      for (size_t k = 1; k < p.size(); ++k)
        s = add(s, apply(Op::Sq, {sub(p[k], num(o.centre[k]))}));
      return {{"", sub(s, num((o.radius + radius) * (o.radius + radius)))}};
    }
    case ObstacleSpec::Shape::Superellipse: {
      Expr s;
      for (size_t k = 0; k < p.size(); ++k) {
        const Expr term =
            apply(Op::Pow, {apply(Op::Div, {sub(p[k], num(o.centre[k])), num(o.size[k] + radius)}),
                            num(o.exponent)});
        s = s ? add(s, term) : term;
      }
      return {{"", sub(s, num(1.0))}};
    }
    case ObstacleSpec::Shape::Box:
    case ObstacleSpec::Shape::Polygon: {
      Expr m;
      for (const auto& [n, b] :
           edges(o.shape == ObstacleSpec::Shape::Box ? box_vertices(o) : o.vertices)) {
        const Expr d = sub(dot(n, p), num(b));
        m = m ? apply(Op::Max, {m, d}) : d;
      }
      return {{"", sub(m, num(radius))}};
    }
    case ObstacleSpec::Shape::HalfPlane:
      return {{"", sub(num(o.upper - radius * norm(o.normal)), dot(o.normal, p))}};
    case ObstacleSpec::Shape::Lane: {
      const double r = radius * norm(o.normal);
      return {{"upper", sub(num(o.upper - r), dot(o.normal, p))},
              {"lower", sub(dot(o.normal, p), num(o.lower + r))}};
    }
  }
  return {};
}

class Lowering {
 public:
  Lowering(const Game& game, int horizon, Geometry& out)
      : game_(game), T_(horizon), out_(out), lowered_(game) {
    for (size_t a = 0; a < game.agents.size(); ++a)
      index_[game.agents[a].name] = static_cast<int>(a);
    for (const auto& c : game.constraints) names_.insert(c.name);
  }

  Game run() {
    out_ = Geometry{};
    for (const AgentSpec& a : game_.agents) {
      out_.positions.push_back(position_states(a));
      out_.radii.push_back(a.radius);
    }
    for (const CollisionSpec& c : game_.collisions) collisions(c);
    for (const ObstacleSpec& o : game_.obstacles) obstacle(o);
    return std::move(lowered_);
  }

 private:
  std::vector<std::string> position_states(const AgentSpec& a) const {
    if (a.position.empty()) return {};
    const VectorSpec* v = a.find_vector(a.position);
    if (!v) return {};
    for (const auto& c : v->components)
      if (std::none_of(a.states.begin(), a.states.end(),
                       [&](const StateSpec& s) { return s.name == c; }))
        return {};
    return v->components;
  }
  int agent_index(const std::string& agent) const { return index_.at(agent); }
  const std::vector<std::string>& position(const std::string& agent,
                                           const SourceLocation& where) const {
    const int a = agent_index(agent);
    const auto& p = out_.positions[static_cast<size_t>(a)];
    if (p.empty())
      throw InputError(where, -1,
                       "agent '" + agent +
                           "' has no position made of states: give it a model, or vectors "
                           "{p: [px, py]} of states and position: p");
    return p;
  }
  std::vector<int> stages(const StageSet& s, const SourceLocation& where) const {
    try {
      return s.resolve(T_);
    } catch (const std::domain_error& e) {
      throw InputError(where, -1, e.what());
    }
  }
  // The position of `agent` at fraction s of the way from stage t to t + 1 (s = 0: stage t).
  static Vec at(const std::string& agent, const std::vector<std::string>& p, double s) {
    Vec out;
    for (const auto& c : p) {
      const Expr now = var(agent, c, StageRef{StageRef::Base::Current, 0});
      if (s == 0.0) {
        out.push_back(now);
        continue;
      }
      const Expr next = var(agent, c, StageRef{StageRef::Base::Current, 1});
      out.push_back(add(mul(num(1.0 - s), now), mul(num(s), next)));
    }
    return out;
  }
  // The stages t of `list` whose segment [t, t + 1] is in it too (a horizon of 10^6 stages:
  // no search per stage).
  static std::vector<int> segments(std::vector<int> list) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    std::vector<int> out;
    for (size_t k = 0; k + 1 < list.size(); ++k)
      if (list[k + 1] == list[k] + 1) out.push_back(list[k]);
    return out;
  }
  void add_constraint(const std::string& name, Expr g, std::vector<int> stages, Sharing sharing,
                      const std::string& owner, const SourceLocation& where) {
    ConstraintSpec c;
    c.name = name;
    c.comparison = Comparison{std::move(g), Relation::GreaterEqual, num(0.0)};
    c.stages = StageSet::of(std::move(stages));
    c.sharing = sharing;
    c.owner = owner;
    c.where = where;
    if (!names_.insert(c.name).second)
      throw InputError(where, -1, "a constraint named '" + c.name + "' exists already");
    if (!c.stages.list.empty()) lowered_.constraints.push_back(std::move(c));
  }

  void collisions(const CollisionSpec& c) {
    const std::vector<int> list = stages(c.stages, c.where);
    for (const auto& [a, b] : c.pairs) {
      const auto& pa = position(a, c.where);
      const auto& pb = position(b, c.where);
      if (pa.size() != pb.size())
        throw InputError(
            c.where, -1,
            "agents '" + a + "' and '" + b + "' have positions of different dimensions");
      const AgentSpec& A = game_.agents[static_cast<size_t>(agent_index(a))];
      const AgentSpec& B = game_.agents[static_cast<size_t>(agent_index(b))];
      const double d = A.radius + B.radius;
      const std::string name = c.name + "/" + a + "/" + b;
      out_.pairs.push_back({name, agent_index(a), agent_index(b), d, list});
      for (int m = 0; m < c.substeps; ++m) {
        const double s = static_cast<double>(m) / c.substeps;
        const Vec x = at(a, pa, s), y = at(b, pb, s);
        Expr dist = apply(Op::Sq, {sub(x[0], y[0])});
        for (size_t k = 1; k < x.size(); ++k) dist = add(dist, apply(Op::Sq, {sub(x[k], y[k])}));
        add_constraint(m == 0 ? name : name + "/s" + std::to_string(m), sub(dist, num(d * d)),
                       m == 0 ? list : segments(list), Sharing::Shared, "", c.where);
      }
    }
  }

  void obstacle(const ObstacleSpec& o) {
    const std::vector<int> list = stages(o.stages, o.where);
    for (const std::string& agent : o.agents) {
      const auto& p = position(agent, o.where);
      const size_t dim =
          o.shape == ObstacleSpec::Shape::Circle ? o.centre.size()
          : o.shape == ObstacleSpec::Shape::HalfPlane || o.shape == ObstacleSpec::Shape::Lane
              ? o.normal.size()
              : 2;
      if (p.size() != dim)
        throw InputError(o.where, -1,
                         "obstacle '" + o.name + "' is " + std::to_string(dim) +
                             "-D and the position of agent '" + agent + "' is " +
                             std::to_string(p.size()) + "-D");
      const int a = agent_index(agent);
      const double r = game_.agents[static_cast<size_t>(a)].radius;
      const std::string name = o.name + "/" + agent;
      out_.obstacles.push_back({name, o, a, r, list});
      for (int m = 0; m < o.substeps; ++m) {
        const double s = static_cast<double>(m) / o.substeps;
        for (auto& [side, g] : obstacle_constraints(o, r, at(agent, p, s))) {
          std::string n = side.empty() ? name : name + "/" + side;
          if (m > 0) n += "/s" + std::to_string(m);
          add_constraint(n, g, m == 0 ? list : segments(list), Sharing::Private, agent, o.where);
        }
      }
    }
  }

  const Game& game_;
  int T_;
  Geometry& out_;
  Game lowered_;
  std::unordered_map<std::string, int> index_;  // agents by name
  std::unordered_set<std::string> names_;       // constraint names taken
};

// The closest approach of two bodies moving linearly from (a0, b0) to (a1, b1) over s in [0, 1].
std::pair<double, double> closest_approach(std::span<const double> d0, std::span<const double> d1) {
  double dd = 0, d0dd = 0;
  for (size_t k = 0; k < d0.size(); ++k) {
    const double v = d1[k] - d0[k];
    dd += v * v;
    d0dd += d0[k] * v;
  }
  const double s = dd > 0 ? std::clamp(-d0dd / dd, 0.0, 1.0) : 0.0;
  double dist = 0;
  for (size_t k = 0; k < d0.size(); ++k) {
    const double v = d0[k] + s * (d1[k] - d0[k]);
    dist += v * v;
  }
  return {std::sqrt(dist), s};
}

}  // namespace

Game lower_geometry(const Game& game, int horizon, Geometry& out) {
  return Lowering(game, horizon, out).run();
}

double obstacle_clearance(const ObstacleSpec& o, double radius, std::span<const double> p) {
  auto dot_n = [&] {
    double s = 0;
    for (size_t k = 0; k < p.size(); ++k) s += o.normal[k] * p[k];
    return s;
  };
  switch (o.shape) {
    case ObstacleSpec::Shape::Circle: {
      double s = 0;
      for (size_t k = 0; k < p.size(); ++k) s += (p[k] - o.centre[k]) * (p[k] - o.centre[k]);
      return std::sqrt(s) - (o.radius + radius);
    }
    case ObstacleSpec::Shape::Superellipse: {
      double s = 0;
      for (size_t k = 0; k < p.size(); ++k)
        s += std::pow(std::fabs(p[k] - o.centre[k]) / (o.size[k] + radius), o.exponent);
      return s - 1.0;
    }
    case ObstacleSpec::Shape::Box:
    case ObstacleSpec::Shape::Polygon: {
      double m = -std::numeric_limits<double>::infinity();
      for (const auto& [n, b] :
           edges(o.shape == ObstacleSpec::Shape::Box ? box_vertices(o) : o.vertices))
        m = std::max(m, n[0] * p[0] + n[1] * p[1] - b);
      return m - radius;
    }
    case ObstacleSpec::Shape::HalfPlane:
      return (o.upper - dot_n()) / norm(o.normal) - radius;
    case ObstacleSpec::Shape::Lane: {
      const double v = dot_n();
      return std::min(o.upper - v, v - o.lower) / norm(o.normal) - radius;
    }
  }
  return 0.0;
}

std::vector<CollisionEvent> continuous_collisions(const Geometry& geometry,
                                                  const std::vector<StateInfo>& labels,
                                                  std::span<const double> states, double tolerance,
                                                  int subsamples) {
  std::vector<CollisionEvent> out;
  if (geometry.empty()) return out;
  // index[agent][component][stage] into `states`
  std::map<std::pair<int, std::string>, std::map<int, size_t>> where;
  for (size_t k = 0; k < labels.size(); ++k)
    where[{labels[k].agent, labels[k].name}][labels[k].stage] = k;
  auto position = [&](int agent, int stage) {
    std::vector<double> p;
    for (const auto& c : geometry.positions[static_cast<size_t>(agent)])
      p.push_back(states[where.at({agent, c}).at(stage)]);
    return p;
  };
  // The segments [t, t + 1] both of whose ends are among a constraint's stages.
  auto segments_of = [](const std::vector<int>& stages) {
    std::vector<int> s = stages, out;
    std::sort(s.begin(), s.end());
    for (size_t k = 0; k + 1 < s.size(); ++k)
      if (s[k + 1] == s[k] + 1) out.push_back(s[k]);
    return out;
  };
  for (const ResolvedPair& pr : geometry.pairs)
    for (int t : segments_of(pr.stages)) {
      const auto a0 = position(pr.a, t), a1 = position(pr.a, t + 1);
      const auto b0 = position(pr.b, t), b1 = position(pr.b, t + 1);
      std::vector<double> d0(a0.size()), d1(a0.size());
      for (size_t k = 0; k < a0.size(); ++k) d0[k] = a0[k] - b0[k], d1[k] = a1[k] - b1[k];
      const auto [dist, s] = closest_approach(d0, d1);
      if (pr.distance - dist > tolerance) out.push_back({true, pr.name, t, s, pr.distance - dist});
    }
  for (const ResolvedObstacle& ob : geometry.obstacles)
    for (int t : segments_of(ob.stages)) {
      const auto p0 = position(ob.agent, t), p1 = position(ob.agent, t + 1);
      CollisionEvent worst{false, ob.name, t, 0.0, tolerance};
      std::vector<double> p(p0.size());
      for (int m = 0; m <= subsamples; ++m) {
        const double s = static_cast<double>(m) / subsamples;
        for (size_t k = 0; k < p.size(); ++k) p[k] = p0[k] + s * (p1[k] - p0[k]);
        const double depth = -obstacle_clearance(ob.spec, ob.radius, p);
        if (depth > worst.depth) worst.depth = depth, worst.fraction = s;
      }
      if (worst.depth > tolerance) out.push_back(worst);
    }
  return out;
}

}  // namespace coordkit::problems
