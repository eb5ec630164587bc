// The 3-D BEM's costs at ~5k and ~10k triangles (docs/bem3d.md): dense assembly, the dense solve
// (the reference path), the step solver's one-off setup (scene assembled and factored) and one
// step with a moving two-electrode robot, side by side in one process.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"
#include "efish/bem3d/step_solver.h"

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
  const Layout3 L = Layout3::Of(mesh, {});
  const std::vector<Facet> facets = FacetsOf(mesh);
  Eigen::MatrixXd A(L.size, L.size);
  Eigen::VectorXd b(L.size);
  for (auto _ : state) {
    A.setZero();
    b.setZero();
    Block3 block{A, b, 0, 0};
    AddElementPairs3(mesh, L, facets, {}, 0, mesh.size(), 0, mesh.size(), block);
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
    StepSolver3 step(scene);
    benchmark::DoNotOptimize(&step);
  }
  state.counters["scene_triangles"] = scene.size();
}

void BM_Step(benchmark::State& state) {
  const Mesh scene = Scene(ScaleFor(static_cast<int>(state.range(0))));
  StepSolver3 step(scene);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(step.Solve(Robot(k++ % 8)).q.data());
  state.counters["robot_triangles"] = Robot(0).size();
}

BENCHMARK(BM_DenseAssembly)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_DenseSolve)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_StepSetup)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Step)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace efish::bem3d

BENCHMARK_MAIN();
