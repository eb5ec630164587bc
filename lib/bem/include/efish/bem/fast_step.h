// The fast electric step (docs/bem.md, "The fast step"): the reuse path's Schur complement on
// the robot's unknowns, with the robot-scene blocks replaced by expansions about a fixed centre
// near the robot. The robot lies in a disc of radius rho about the centre; the scene elements
// farther than R = rho / ratio see the robot through a multipole expansion of its sources, and
// the robot sees them through a local expansion of theirs, both truncated where ratio^(p+1) is
// below the tolerance. Everything that couples the scene's far elements through the factored
// scene (A_SS^-1 between the two expansions) depends on the centre only: it is computed once per
// centre and kept. Scene elements within R of the centre are coupled exactly, and the robot's
// own block is assembled exactly, as in the reuse path.
//
// Centres sit on a square grid; each step takes the node nearest the robot. A robot that does
// not fit in its centre's disc (a robot that grew) is solved by the reuse path instead, and
// counted. The result agrees with the reuse and dense paths to the tolerance of the expansions.
//
// The robot's system (its unknowns, after the scene is eliminated) changes little from one step
// to the next. Given where each robot element sits on the body (BodyKey), a step is solved by
// GMRES preconditioned with the LU factors of an earlier step, the unknowns of the two steps
// paired by their keys (and the unknowns without a pair, elements new near the joints, by
// their own block of the robot's self matrix, taken out first), from the previous step's
// solution; the system is formed and factored afresh when GMRES misses its tolerance within
// gmres_max_iterations, and at the step after one that needed more than refactor_after
// (docs/bem.md, "The fast step").
//
// Where the caller has a team of threads, the centre the robot is heading for is prepared ahead
// by a background thread at the lowest priority (it runs on a core that would otherwise be
// idle), the same numbers a step would have computed on arriving (docs/bem.md, "Threads").
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "efish/bem/step_solver.h"
#include "efish/core/threads.h"

namespace efish::bem {

struct FastStepOptions {
  /// rho / R: the expansions converge like ratio^p. Smaller = fewer terms, more exact near pairs.
  double ratio = 0.6;
  /// Truncation: the number of terms p is the smallest with ratio^(p+1) <= tolerance (p = 27).
  /// The bound is the worst pair's (a robot point at rho, a scene point at R); the expansions
  /// move the currents by ~1e-11 of the dense solve (docs/bem.md, "The expansions' accuracy").
  double tolerance = 1e-6;
  /// Grid of centres [m]; 0 = half the first robot's radius.
  double spacing_m = 0.0;
  /// rho = margin x (the first robot's radius about its box centre) + the grid's half diagonal.
  double margin = 1.15;
  /// Centres kept (each ~ n_S x 2 x terms doubles: 0.35 MB at M ~ 1000); the cache is emptied
  /// when it would grow past this. The default run visits 67 grid nodes in 60 s.
  int max_centres = 128;
  /// Reuse an earlier step's factors through GMRES (needs the robot's BodyKeys).
  bool iterative = true;
  /// GMRES stops when |b - S y| <= tolerance |b| (the residual checked at the end is formed
  /// from the iterations' own products); the currents then lie within ~2e-10 (4e-10 over the
  /// default run) of the dense solve's, for the 1e-8 they are asked within.
  double gmres_tolerance = 1e-10;
  /// Past this many iterations the step's system is formed and factored instead.
  int gmres_max_iterations = 20;
  /// A step that took more iterations has the next one form and factor its system afresh.
  int refactor_after = 14;
};

/// Where a robot element sits on the body: the rigid piece (module) it belongs to and its
/// midpoint in that piece's frame. Two elements with the same part and nearby local midpoints
/// (within half an element) at two steps are taken as the same piece of skin.
/// With `ends` (both end points in the same frame), an element whose ends match one of the
/// last step's to 1e-13 m is that element moved rigidly: its kernel values with the other such
/// elements of its part are the last step's (the self block of a rigid piece does not change).
struct BodyKey {
  int part = 0;
  Vec2 local = Vec2::Zero();
  bool ends = false;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
};

struct FastStepStats {
  long steps = 0;          ///< solves by the expansions
  long fallbacks = 0;      ///< solves handed to the reuse path (robot outside its centre's disc)
  long centres = 0;        ///< centres prepared (each costs about one reuse step's products)
  long centres_ahead = 0;  ///< of those, prepared ahead in the background
  int terms = 0;           ///< p
  int near_elements = 0;   ///< scene elements coupled exactly at the last step
  double rho_m = 0.0;      ///< the disc the robot must lie in
  long factored = 0;       ///< steps whose robot system was formed and LU-factored
  long iterated = 0;       ///< steps solved by GMRES on an earlier step's factors
  long iterations = 0;     ///< GMRES iterations of those steps
  long gmres_misses = 0;   ///< GMRES attempts that missed the tolerance (then factored)
  long self_pairs = 0;     ///< robot element pairs of the exact self blocks
  long kept_pairs = 0;     ///< of those, kernel values kept from the last step (rigid pieces)
};

struct StepRecord;    // what a step keeps for the next ones (src/robot_reuse.h)
struct SelfKernels;   // the robot's own kernel values at the last step (src/robot_reuse.h)
struct ElementTable;  // a mesh's elements as arrays (src/element_table.h)

class FastStepSolver {
 public:
  explicit FastStepSolver(Mesh scene, SolveOptions options = {}, FastStepOptions fast = {});
  ~FastStepSolver();

  /// Same contract as StepSolver::Solve: the solution indexes combined() (scene, then robot).
  /// `keys`, one per robot element (or none), let later steps reuse this one's factors.
  /// `cores_free` is called once the step goes on alone (core/threads.h), if it gets there.
  Solution Solve(const Mesh& robot, std::span<const BodyKey> keys = {},
                 const CoresFree& cores_free = {});

  /// Waits for the centre being prepared ahead, if any, and keeps it: a sequence of steps with
  /// this between them prepares the same centres ahead however fast the background thread ran.
  void FinishAhead();

  const Mesh& combined() const { return combined_; }
  double log_scale() const { return reuse_.log_scale(); }
  const FastStepStats& stats() const { return stats_; }
  /// The reuse path it falls back on (and is tested against).
  StepSolver& reuse() { return reuse_; }

 private:
  struct Centre;
  struct Ahead;  // a centre being prepared in the background (src/fast_centres.h)
  using Node = std::pair<long, long>;
  const Centre& CentreAt(Node node, const Layout& layout);
  std::unique_ptr<Centre> MakeCentre(Node node, const Mesh& combined, const Layout& layout,
                                     const std::atomic<bool>* cancel = nullptr) const;
  Vec2 NodePoint(Node node) const;  // the grid node's place
  void Keep(Node node, std::unique_ptr<Centre> centre);
  // Takes the background's centre when it is done; when it is `node`'s and not done, cancels it
  // (the step makes that centre itself).
  void AdoptAhead(Node node);
  // Starts preparing the uncached neighbour of `node` nearest where the robot is heading.
  void PrepareAhead(Node node, const Vec2& mid, const Layout& layout);
  Solution SolveExpanded(const Centre& c, const Layout& layout, std::span<const BodyKey> keys,
                         const CoresFree& cores_free);

  StepSolver reuse_;
  SolveOptions options_;
  FastStepOptions fast_;
  FastStepStats stats_;
  Mesh combined_;
  double spacing_ = 0.0;
  Eigen::VectorXd xb_;  // A^-1 b_static: the scene's response to its own data
  std::map<Node, std::unique_ptr<Centre>> centres_;
  // The combined layout's global rows the centres were built for (constant row and gauge).
  int global_key_ = -1;
  std::unique_ptr<StepRecord> factors_;        // the last step whose system was factored
  std::unique_ptr<StepRecord> previous_;       // the last step, when solved by GMRES since
  bool refactor_ = false;                      // the last GMRES took more than refactor_after
  std::unique_ptr<SelfKernels> self_;          // the last step's robot self block, before scatter
  std::unique_ptr<ElementTable> scene_table_;  // the scene's elements, for the near pairs
  std::optional<Vec2> last_mid_;               // the robot's box centre at the last step
  std::unique_ptr<Ahead> ahead_;  // last: joined before the rest is destroyed (~FastStepSolver)
};

}  // namespace efish::bem
