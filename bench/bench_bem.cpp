// Per-step cost of the electric solve at M ~ 1000 (robot ~200 elements in a tank ~800):
// the full reassembly + dense LU baseline against the static-block reuse (Schur) path, run side
// by side in one process; the ratio is printed at the end.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

#include "efish/bem/fast_step.h"
#include "efish/bem/solver.h"
#include "efish/bem/step_solver.h"
#include "efish/electric/meshing.h"

namespace {

using namespace efish;

struct Setup {
  bem::Mesh scene;
  std::vector<bem::Mesh> robots;  // a few poses, cycled through
};

const Setup& GetSetup() {
  static const Setup setup = [] {
    Setup s;
    Scene scene;  // the default 2 m x 1.5 m tank with one insulating cylinder
    scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
    scene.objects.push_back(
        {"A", Shape::Circle(Vec2(0.2, -0.15), 0.05), Material::kInsulating, 0.0, {}, {}});
    ElectricMeshing m;
    m.scene_element_m = 0.0093;  // ~760 tank elements + ~34 on the object
    m.robot_element_m = 0.0052;  // ~200 robot elements with the graded electrode edges
    s.scene = BuildSceneMesh(scene, m);
    RobotGeometry g;
    for (int k = 0; k < 8; ++k) {
      const double t = 0.1 * k;
      s.robots.push_back(BuildRobotMesh(g, Pose2{Vec2(-0.3 + 0.02 * k, 0.01 * k), 0.05 * k},
                                        {0.4 * std::sin(5 * t), 0.4 * std::sin(5 * t - 1.5)}, m));
    }
    std::fprintf(stderr, "scene %d elements, robot %d elements, M = %d\n", s.scene.size(),
                 s.robots[0].size(), s.scene.size() + s.robots[0].size());
    return s;
  }();
  return setup;
}

void BM_DenseStep(benchmark::State& state) {
  const Setup& s = GetSetup();
  std::size_t k = 0;
  for (auto _ : state) {
    bem::Mesh all = s.scene;
    bem::Append(all, s.robots[k++ % s.robots.size()]);
    benchmark::DoNotOptimize(bem::SolveDense(all).q.data());
  }
}
BENCHMARK(BM_DenseStep)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_ReuseStep(benchmark::State& state) {
  const Setup& s = GetSetup();
  static bem::StepSolver solver(s.scene);
  std::size_t k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(solver.Solve(s.robots[k++ % s.robots.size()]).q.data());
}
BENCHMARK(BM_ReuseStep)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The fast step (docs/bem.md, "The fast step"): the same poses; the centres they need are
// prepared before the timing starts (a run reuses them for many steps).
void BM_FastStep(benchmark::State& state) {
  const Setup& s = GetSetup();
  static bem::FastStepSolver solver(s.scene);
  static const bool warm = [&] {
    for (const auto& r : s.robots) solver.Solve(r);
    return true;
  }();
  benchmark::DoNotOptimize(warm);
  std::size_t k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(solver.Solve(s.robots[k++ % s.robots.size()]).q.data());
  state.counters["near"] = solver.stats().near_elements;
  state.counters["terms"] = solver.stats().terms;
  state.counters["rho_mm"] = 1e3 * solver.stats().rho_m;
  state.counters["centres"] = static_cast<double>(solver.stats().centres);
  state.counters["fallbacks"] = static_cast<double>(solver.stats().fallbacks);
}
BENCHMARK(BM_FastStep)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_ReuseSetup(benchmark::State& state) {
  const Setup& s = GetSetup();
  for (auto _ : state) {
    bem::StepSolver solver(s.scene);
    benchmark::DoNotOptimize(&solver);
  }
}
BENCHMARK(BM_ReuseSetup)->Unit(benchmark::kMillisecond)->Iterations(3);

// The element-size case (docs/bem.md, "Element sizes per kind of boundary"): two electrodes of
// radius 5 mm, 0.3 m apart, in the 2 m x 1.5 m insulating tank, from the scene to the current,
// with 5 cm walls and 128 chords per electrode (within 1e-4 of the converged current).
void BM_ElectrodePair(benchmark::State& state) {
  Scene scene;
  scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
  scene.electrodes.push_back({"a", Vec2(-0.15, 0.0), 0.005, 1.0, {}});
  scene.electrodes.push_back({"b", Vec2(0.15, 0.0), 0.005, -1.0, {}});
  ElectricMeshing m;
  m.scene_element_m = 0.05;
  m.electrode_element_m = 2 * kPi * 0.005 / 128;
  int elements = 0;
  for (auto _ : state) {
    const bem::Mesh mesh = BuildSceneMesh(scene, m);
    elements = mesh.size();
    benchmark::DoNotOptimize(bem::ElectrodeCurrents(mesh, bem::SolveDense(mesh), 1.0, 1.0)[5]);
  }
  state.counters["elements"] = elements;
}
BENCHMARK(BM_ElectrodePair)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Records each benchmark's time while the chosen reporter prints it (console, or the JSON of
// --benchmark_format=json), so that the ratio can be printed at the end.
template <class Base>
class Recording : public Base {
 public:
  void ReportRuns(const std::vector<benchmark::BenchmarkReporter::Run>& runs) override {
    for (const auto& r : runs) {
      const std::string name = r.benchmark_name();
      times[name.substr(0, name.find('/'))] = r.GetAdjustedRealTime();
    }
    Base::ReportRuns(runs);
  }
  std::map<std::string, double> times;
};

template <class Reporter>
void RunAndPrintRatio(std::FILE* ratio_out) {
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto d = reporter.times.find("BM_DenseStep"), r = reporter.times.find("BM_ReuseStep");
  const auto f = reporter.times.find("BM_FastStep");
  if (d != reporter.times.end() && r != reporter.times.end()) {
    std::fprintf(ratio_out,
                 "\nper-step: dense %.2f ms, reuse %.2f ms, speed-up %.2fx; reuse rate %.1f Hz\n",
                 d->second, r->second, d->second / r->second, 1000.0 / r->second);
  }
  if (d != reporter.times.end() && f != reporter.times.end()) {
    std::fprintf(ratio_out, "per-step: fast %.3f ms, dense / fast %.1fx; fast rate %.0f Hz\n",
                 f->second, d->second / f->second, 1000.0 / f->second);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  for (int i = 1; i < argc; ++i) json = json || std::string(argv[i]) == "--benchmark_format=json";
  benchmark::Initialize(&argc, argv);
  // With JSON on stdout, the ratio line goes to stderr.
  if (json) {
    RunAndPrintRatio<Recording<benchmark::JSONReporter>>(stderr);
  } else {
    RunAndPrintRatio<Recording<benchmark::ConsoleReporter>>(stdout);
  }
  benchmark::Shutdown();
  return 0;
}
