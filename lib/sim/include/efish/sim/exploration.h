// How a run explores the tank and whether it touches anything (docs/simulator.md, "Exploring
// safely"): distinct contacts, the fraction of the tank's free area the nose has visited, the
// nose's path length and mean speed, and `safe_explore`, the criterion a run passes when it
// never touches and covers at least kSafeExploreCoverage of the tank.
#pragma once

#include <optional>
#include <vector>

#include "efish/core/types.h"
#include "efish/model/scene.h"

namespace efish::sim {

/// The coverage a run must reach to pass `safe_explore`: 5 % of the tank's free cells (cells of
/// one body width) in the run's duration. Chosen from the baselines of docs/simulator.md: over
/// 120 s at the robot's free-swimming speed, a wall follower covers 7.9 % of the default tank, a
/// random walk 15.9 %, and the circling that met the old criterion (a 0.5 m circle) 2.6 %.
inline constexpr double kSafeExploreCoverage = 0.05;

struct Exploration {
  long contacts = 0;  ///< distinct touches: ticks in contact after ticks without
  std::optional<double> first_contact_s;
  std::vector<Vec2> contact_points_m;  ///< the nose at each touch's first tick
  /// Visited free cells / free cells (nothing in unbounded water).
  std::optional<double> coverage;
  long free_cells = 0, visited_cells = 0;
  double path_length_m = 0.0;
  double mean_speed_m_s = 0.0;
  /// No contact and coverage >= kSafeExploreCoverage (false in unbounded water); the run's
  /// result also asks that it lasted its duration (SwimPart::Result).
  bool safe_explore = false;
};

/// Measures a run tick by tick. The grid: square cells of `cell_m` (the robot's width) over the
/// tank's bounding box; a cell is free when its centre is in the tank and in no obstacle (the
/// objects' sections at the robot's height), and visited when a nose sample falls in it (at the
/// electric rate the nose moves a few millimetres between samples, far less than a cell).
class ExplorationMeter {
 public:
  ExplorationMeter(const std::optional<model::Shape>& tank,
                   const std::vector<model::Shape>& obstacles, double cell_m);

  /// One tick: its time, the nose's position, and whether the body touches a wall or an object.
  void Add(double t, const Vec2& nose, bool touching);
  Exploration Result() const;

 private:
  std::optional<model::Shape> tank_;
  double cell_ = 0.0;
  Vec2 origin_ = Vec2::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<char> free_, visited_;  // per cell
  long free_cells_ = 0, visited_cells_ = 0;
  long contacts_ = 0;
  std::vector<Vec2> contact_points_;
  bool touching_ = false;
  std::optional<double> first_contact_s_;
  std::optional<Vec2> last_;
  double first_t_ = 0.0, last_t_ = 0.0, path_ = 0.0;
};

}  // namespace efish::sim
