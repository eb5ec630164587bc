// The 3-D BEM's costs (docs/bem3d.md), side by side in one process: at ~5k and ~10k triangles
// dense assembly, the dense solve (the reference path), the step solver's one-off setup (scene
// assembled and factored) and one step with a moving two-electrode robot; from ~2k to ~1e5
// triangles the compressed solve (BM_Compressed3Solve), its product by the system matrix
// (BM_Compressed3Matvec) and the dense solve where it fits (BM_Dense3), with counters for memory,
// GMRES iterations and the currents' error against dense; a step of the default Electro-AmphiBot
// swimming in the default tank by the compressed step (BM_Compressed3Step; the bent robot of one
// triangulation, its links' own layers kept or not: BM_Compressed3StepBent) and by the dense step
// solver (BM_DenseStep3), the element sizes scaled by range(0) / 100.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <span>

#include "efish/bem3d/compressed.h"
#include "efish/bem3d/compressed_step.h"
#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"
#include "efish/bem3d/step_solver.h"
#include "efish/electric/robot3d.h"
#include "efish/electric/robot3d_bent.h"
#include "efish/model/robot_geometry.h"

namespace efish::bem3d {
namespace {

// A 2 m x 1.5 m x 0.3 m tank graded toward the robot at its centre, and one insulating sphere.
Mesh Scene(double scale) {
  Mesh scene;
  BoxSurface box;
  box.lo = Vec3(-1.0, -0.75, 0.0);
  box.hi = Vec3(1.0, 0.75, 0.3);
  box.element_m = 0.12 * scale;
  box.focus = Vec3(0.0, 0.0, 0.15);
  box.focus_element_m = 0.02 * scale;
  AddBox(scene, box);
  AddRingSurface(scene, Sphere(Vec3(0.1, -0.12, 0.15), 0.05, 12));
  return scene;
}

Mesh Robot(int k) {
  Mesh robot;
  for (int i = 0; i < 2; ++i) {
    RingSurface s = Sphere(Vec3(-0.2 + 0.01 * k + (i ? 0.1 : 0.0), 0.0, 0.15), 0.0075, 8);
    const double v = i ? 5.0 : -5.0;
    s.bc = [v, i](const Vec3&, double) { return ElementBc{Bc::kDirichlet, v, i}; };
    AddRingSurface(robot, s);
  }
  return robot;
}

// Scale of the element sizes for about 5k and 10k triangles in all.
double ScaleFor(int thousands) {
  return thousands >= 10 ? 0.69 : 1.0;
}

const Mesh& Combined(int thousands) {
  static std::map<int, Mesh> cache;
  auto it = cache.find(thousands);
  if (it == cache.end()) {
    Mesh m = Scene(ScaleFor(thousands));
    Append(m, Robot(0));
    std::fprintf(stderr, "~%dk case: %d triangles\n", thousands, m.size());
    it = cache.emplace(thousands, std::move(m)).first;
  }
  return it->second;
}

void BM_DenseAssembly(benchmark::State& state) {
  const Mesh& mesh = Combined(static_cast<int>(state.range(0)));
  const Layout L = LayoutOf(mesh, {});
  const std::vector<Facet> facets = FacetsOf(mesh);
  Eigen::MatrixXd A(L.size, L.size);
  Eigen::VectorXd b(L.size);
  for (auto _ : state) {
    A.setZero();
    b.setZero();
    Block block{A, b, 0, 0};
    AddElementPairs(mesh, L, facets, {}, 0, mesh.size(), 0, mesh.size(), block);
    benchmark::DoNotOptimize(A.data());
  }
  state.counters["triangles"] = mesh.size();
}

void BM_DenseSolve(benchmark::State& state) {
  const Mesh& mesh = Combined(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(SolveDense(mesh).q.data());
  state.counters["triangles"] = mesh.size();
}

void BM_StepSetup(benchmark::State& state) {
  const Mesh scene = Scene(ScaleFor(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    StepSolver step(scene);
    benchmark::DoNotOptimize(&step);
  }
  state.counters["scene_triangles"] = scene.size();
}

void BM_Step(benchmark::State& state) {
  const Mesh scene = Scene(ScaleFor(static_cast<int>(state.range(0))));
  StepSolver step(scene);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(step.Solve(Robot(k++ % 8)).q.data());
  state.counters["robot_triangles"] = Robot(0).size();
}

// The same scene and robot at about `thousands` thousand triangles: the element sizes scaled
// by bisection on the count.
const Mesh& Sized(int thousands) {
  static std::map<int, Mesh> cache;
  auto it = cache.find(thousands);
  if (it != cache.end()) return it->second;
  double lo = 0.05, hi = 3.0;
  Mesh m;
  for (int k = 0; k < 30; ++k) {
    const double mid = std::sqrt(lo * hi);
    m = Scene(mid);
    Append(m, Robot(0));
    if (m.size() > 1000 * thousands) {
      lo = mid;
    } else {
      hi = mid;
    }
    if (std::abs(m.size() - 1000.0 * thousands) < 20.0 * thousands) break;
  }
  std::fprintf(stderr, "~%dk case: %d triangles\n", thousands, m.size());
  return cache.emplace(thousands, std::move(m)).first->second;
}

// The dense currents of a sized case (computed once; empty above 12k triangles).
const std::vector<double>& DenseCurrents(int thousands) {
  static std::map<int, std::vector<double>> cache;
  auto it = cache.find(thousands);
  if (it != cache.end()) return it->second;
  const Mesh& mesh = Sized(thousands);
  std::vector<double> I;
  if (mesh.size() <= 12000) I = ElectrodeCurrents(mesh, SolveDense(mesh), 0.04);
  return cache.emplace(thousands, I).first->second;
}

void BM_Dense3(benchmark::State& state) {
  const Mesh& mesh = Sized(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(SolveDense(mesh).q.data());
  state.counters["triangles"] = mesh.size();
  state.counters["bytes"] = 8.0 * mesh.size() * mesh.size();
}

void BM_Compressed3Solve(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const Mesh& mesh = Sized(k);
  const std::vector<double>& dense = DenseCurrents(k);
  CompressedStats st;
  std::vector<double> I;
  for (auto _ : state) I = ElectrodeCurrents(mesh, SolveCompressed(mesh, {}, {}, &st), 0.04);
  state.counters["triangles"] = mesh.size();
  state.counters["bytes"] = static_cast<double>(st.bytes + st.preconditioner_bytes);
  state.counters["iterations"] = st.iterations;
  state.counters["max_rank"] = st.max_rank;
  state.counters["compress_s"] = st.compress_s;
  state.counters["gmres_s"] = st.solve_s;
  if (!dense.empty()) {
    double err = 0.0;
    for (std::size_t i = 0; i < I.size(); ++i)
      err = std::max(err, std::abs(I[i] - dense[i]) / std::abs(dense[i]));
    state.counters["error_vs_dense"] = err;
  }
}

void BM_Compressed3Matvec(benchmark::State& state) {
  const Mesh& mesh = Sized(static_cast<int>(state.range(0)));
  const CompressedSystem system(mesh, {}, {});
  const Eigen::VectorXd x = Eigen::VectorXd::Ones(system.layout().size);
  Eigen::VectorXd y;
  for (auto _ : state) {
    system.Apply(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["triangles"] = mesh.size();
}

// The default robot and tank (docs/scenario.md's mesh_3d defaults), element sizes times `scale`.
electric::Meshing3 DefaultMeshing(double scale) {
  electric::Meshing3 m;
  m.robot_element_m *= scale;
  m.electrode_element_m *= scale;
  m.tank_element_m *= scale;
  m.tank_focus_element_m *= scale;
  return m;
}

Mesh DefaultTank(const electric::Meshing3& m) {
  Mesh scene;
  BoxSurface box;
  box.lo = Vec3(-1.0, -0.75, 0.0);
  box.hi = Vec3(1.0, 0.75, 0.3);
  box.element_m = m.tank_element_m;
  box.focus_element_m = m.tank_focus_element_m;
  box.focus = Vec3(0.0, 0.0, 0.15);
  AddBox(scene, box);
  return scene;
}

// Step k of a swim sampled at 20 Hz: the nose advancing 4 mm a step, the joints at 0.8 Hz.
Mesh SwimmingRobot(int k, const electric::Meshing3& m) {
  const double t = 0.05 * k, w = 2 * 3.141592653589793 * 0.8;
  const Pose2 nose{Vec2(-0.6 + 0.004 * k, 0.01 * std::sin(w * t)), 0.1 * std::sin(w * t)};
  return electric::BuildRobotMesh3(model::RobotGeometry{}, nose,
                                   {0.35 * std::sin(w * t), 0.35 * std::sin(w * t - 1.2)}, 0.15, m);
}
Mesh BentSwimmingRobot(const electric::BentRobotMesh3& bent, int k) {
  const double t = 0.05 * k, w = 2 * 3.141592653589793 * 0.8;
  const Pose2 nose{Vec2(-0.6 + 0.004 * k, 0.01 * std::sin(w * t)), 0.1 * std::sin(w * t)};
  return bent.At(nose, {0.35 * std::sin(w * t), 0.35 * std::sin(w * t - 1.2)});
}

// The steps of `step` along the swim `robot(k)` (the first, from zero, before the timed ones),
// with the rigid groups given, and their counters: the mean iterations, initial residual, kept
// groups and phases, the memory, and the last step's currents against a dense solve of its mesh.
void StepAlongSwim(benchmark::State& state, CompressedStep& step,
                   const std::function<Mesh(int)>& robot, std::span<const int> groups) {
  int k = 0;
  StepStats st;
  double iterations = 0, fell_back = 0, compress = 0, precondition = 0, gmres = 0, kept = 0,
         initial = 0;
  Solution last = step.Solve(robot(k++), groups);
  for (auto _ : state) {
    last = step.Solve(robot(k++), groups, &st);
    benchmark::DoNotOptimize(last.q.data());
    iterations += st.solve.iterations;
    fell_back += st.fell_back;
    compress += st.compress_s;
    precondition += st.precondition_s;
    gmres += st.gmres_s;
    kept += st.kept_groups;
    initial += st.solve.initial_residual;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["triangles"] = step.combined().size();
  state.counters["iterations"] = iterations / n;
  state.counters["fell_back"] = fell_back;
  state.counters["kept_groups"] = kept / n;
  state.counters["initial_residual"] = initial / n;
  state.counters["compress_s"] = compress / n;
  state.counters["precondition_s"] = precondition / n;
  state.counters["gmres_s"] = gmres / n;
  state.counters["scene_bytes"] = st.scene_bytes;
  state.counters["step_bytes"] = st.robot_bytes;
  const std::vector<double> I = ElectrodeCurrents(step.combined(), last, 0.04);
  const std::vector<double> J =
      ElectrodeCurrents(step.combined(), SolveDense(step.combined()), 0.04);
  double err = 0.0;
  for (std::size_t i = 0; i < I.size(); ++i) err = std::max(err, std::abs(I[i] / J[i] - 1.0));
  state.counters["error_vs_dense"] = err;
}

void BM_Compressed3Step(benchmark::State& state) {
  const electric::Meshing3 m = DefaultMeshing(state.range(0) / 100.0);
  CompressedStep step(DefaultTank(m));
  StepAlongSwim(state, step, [&](int k) { return SwimmingRobot(k, m); }, {});
}

// The same swim with one robot triangulation for every pose (BentRobotMesh3), warm starts by
// index; range(1) = 1: each link's own layers and preconditioner blocks kept from the first step
// (0: every layer made at every step, the reference for the keeping's gain).
void BM_Compressed3StepBent(benchmark::State& state) {
  const electric::Meshing3 m = DefaultMeshing(state.range(0) / 100.0);
  CompressedStep step(DefaultTank(m));
  const electric::BentRobotMesh3 bent(model::RobotGeometry{}, 0.15, m);
  const std::vector<int> none;
  StepAlongSwim(
      state, step, [&](int k) { return BentSwimmingRobot(bent, k); },
      state.range(1) ? bent.rigid_link() : none);
}

// The bent robot's step with its links kept at other settings: range(1) the preconditioner's
// cluster size (default 256), range(2) -log10 of GMRES's tolerance (default 10).
void BM_Compressed3StepBentSettings(benchmark::State& state) {
  const electric::Meshing3 m = DefaultMeshing(state.range(0) / 100.0);
  CompressOptions o;
  o.precondition_size = static_cast<int>(state.range(1));
  o.gmres_tolerance = std::pow(10.0, -static_cast<double>(state.range(2)));
  CompressedStep step(DefaultTank(m), {}, o);
  const electric::BentRobotMesh3 bent(model::RobotGeometry{}, 0.15, m);
  StepAlongSwim(
      state, step, [&](int k) { return BentSwimmingRobot(bent, k); }, bent.rigid_link());
}

// The same bent robot in unbounded water with no scene (the free-space table's solves): range(1)
// = 0 is a fresh compressed solve of the robot at every step, 1 keeps each link's own layers.
void BM_Compressed3StepBentFree(benchmark::State& state) {
  const electric::Meshing3 m = DefaultMeshing(state.range(0) / 100.0);
  CompressedStep step(Mesh{});
  const electric::BentRobotMesh3 bent(model::RobotGeometry{}, 0.15, m);
  const std::vector<int> none;
  StepAlongSwim(
      state, step, [&](int k) { return BentSwimmingRobot(bent, k); },
      state.range(1) ? bent.rigid_link() : none);
}

void BM_DenseStep3(benchmark::State& state) {
  const electric::Meshing3 m = DefaultMeshing(state.range(0) / 100.0);
  StepSolver step(DefaultTank(m));
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(step.Solve(SwimmingRobot(k++, m)).q.data());
  state.counters["triangles"] = step.combined().size();
}

BENCHMARK(BM_Dense3)->Arg(2)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Compressed3Solve)
    ->Arg(2)
    ->Arg(5)
    ->Arg(10)
    ->Arg(15)
    ->Arg(30)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Compressed3Matvec)
    ->Arg(2)
    ->Arg(10)
    ->Arg(30)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_DenseAssembly)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_DenseSolve)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_StepSetup)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Step)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Compressed3Step)->Arg(200)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(8);
BENCHMARK(BM_Compressed3StepBent)
    ->Args({200, 1})
    ->Args({100, 0})
    ->Args({100, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(8);
BENCHMARK(BM_Compressed3StepBentSettings)
    ->Args({100, 256, 10})
    ->Args({100, 512, 10})
    ->Args({100, 1024, 10})
    ->Args({100, 256, 8})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(8);
BENCHMARK(BM_Compressed3StepBentFree)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(8);
BENCHMARK(BM_DenseStep3)->Arg(200)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace efish::bem3d

BENCHMARK_MAIN();
