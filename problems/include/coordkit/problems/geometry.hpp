#pragma once
// The geometry of a robot game: agents' bodies (position vector and radius), collision
// avoidance between pairs (`collisions:`) and static obstacles (`obstacles:`), as compile()
// resolved them at its horizon; and the check between samples that a solution's straight-line
// motion from stage to stage keeps them apart (continuous collision checks).
#include <span>
#include <string>
#include <vector>

#include "coordkit/problems/game.hpp"

namespace coordkit::problems {

struct ResolvedPair {
  std::string name;       // the constraint's name: NAME/a/b
  int a = 0, b = 0;       // agent indices
  double distance = 0.0;  // the sum of the radii
  std::vector<int> stages;
};

struct ResolvedObstacle {
  std::string name;  // NAME/agent
  ObstacleSpec spec;
  int agent = 0;
  double radius = 0.0;
  std::vector<int> stages;
};

struct Geometry {
  // Per agent, the state names of its position ("px", "py"); empty when it has none.
  std::vector<std::vector<std::string>> positions;
  std::vector<double> radii;  // per agent
  std::vector<ResolvedPair> pairs;
  std::vector<ResolvedObstacle> obstacles;
  bool empty() const { return pairs.empty() && obstacles.empty(); }
};

// How far a body of `radius` at p is outside the obstacle (negative: inside): metres for every
// shape but the superellipse, whose clearance is its (dimensionless) level minus 1.
double obstacle_clearance(const ObstacleSpec& o, double radius, std::span<const double> p);

// A violation between two samples: on the segment from stage `stage` to stage + 1 (at fraction
// s of it) the bodies overlap by `depth` (metres; superellipses: level units), while both
// samples may satisfy the constraint.
struct CollisionEvent {
  bool pair = true;  // a pair of agents, else an obstacle
  std::string name;  // the constraint's name (collision/a/b, pillar/a)
  int stage = 1;
  double fraction = 0.0;
  double depth = 0.0;
};

// Every pair and obstacle of `geometry` checked on the straight segments between consecutive
// samples of the state trajectory `states` (CompiledGame::state_trajectory order, `labels` its
// StateInfo): pairs in closed form (the minimum distance of two linear motions), obstacles at
// `subsamples` points per segment. Violations deeper than `tolerance`, worst per segment.
struct StateInfo;
std::vector<CollisionEvent> continuous_collisions(const Geometry& geometry,
                                                  const std::vector<StateInfo>& labels,
                                                  std::span<const double> states,
                                                  double tolerance = 1e-9, int subsamples = 32);

}  // namespace coordkit::problems
