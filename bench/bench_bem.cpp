// Per-step cost of the electric solve at M ~ 1000 (robot ~200 elements in a tank ~800):
// the full reassembly + dense LU baseline against the static-block reuse (Schur) path, run side
// by side in one process; the ratio is printed at the end.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "efish/bem/fast_step.h"
#include "efish/bem/solver.h"
#include "efish/bem/step_solver.h"
#include "efish/electric/meshing.h"
#include "efish/model/robot_geometry.h"

namespace {

using namespace efish;

struct Setup {
  bem::Mesh scene;
  std::vector<bem::Mesh> robots;                // a swim at 20 Hz, cycled through
  std::vector<std::vector<bem::BodyKey>> keys;  // where each robot element sits on the body
};

const Setup& GetSetup() {
  static const Setup setup = [] {
    Setup s;
    model::Scene scene;  // the default 2 m x 1.5 m tank with one insulating cylinder
    scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
    scene.objects.push_back({"A",
                             model::Shape::Circle(Vec2(0.2, -0.15), 0.05),
                             model::Material::kInsulating,
                             0.0,
                             {},
                             {}});
    electric::ElectricMeshing m;
    m.scene_element_m = 0.0093;  // ~760 tank elements + ~34 on the object
    m.robot_element_m = 0.0052;  // ~200 robot elements with the graded electrode edges
    s.scene = electric::BuildSceneMesh(scene, m);
    // The default gait (25 deg at 0.8 Hz) sampled at the electric rate, 20 Hz, for 3.2 s of a
    // swim at 0.13 m/s on a gentle curve, past the cylinder; the cycle then jumps back.
    model::RobotGeometry g;
    for (int k = 0; k < 64; ++k) {
      const double t = 0.05 * k, w = 2 * kPi * 0.8, a = 25.0 * kPi / 180;
      const Pose2 nose{Vec2(-0.3 + 0.13 * t, 0.02 * std::sin(0.5 * t)), 0.01 * std::cos(0.5 * t)};
      const std::array<double, 2> q = {a * std::sin(w * t), a * std::sin(w * t - 1.0)};
      s.robots.push_back(electric::BuildRobotMesh(g, nose, q, m));
      s.keys.push_back(electric::RobotBodyKeys(g, nose, q, s.robots.back()));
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

// The fast step (docs/bem.md, "The fast step"): the same poses in the same order, each step
// reusing an earlier one's factors as a run does (BM_FastStep), or forming and factoring its
// own system (BM_FastStepFactored); the centres they need are prepared before the timing
// starts (a run reuses them for many steps).
void FastStep(benchmark::State& state, bool iterative) {
  const Setup& s = GetSetup();
  bem::FastStepOptions o;
  o.iterative = iterative;
  bem::FastStepSolver solver(s.scene, {}, o);
  for (std::size_t k = 0; k < s.robots.size(); ++k) solver.Solve(s.robots[k], s.keys[k]);
  const bem::FastStepStats before = solver.stats();
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % s.robots.size();
    benchmark::DoNotOptimize(solver.Solve(s.robots[i], s.keys[i]).q.data());
  }
  const bem::FastStepStats& st = solver.stats();
  const double steps = static_cast<double>(st.steps - before.steps);
  state.counters["near"] = st.near_elements;
  state.counters["terms"] = st.terms;
  state.counters["rho_mm"] = 1e3 * st.rho_m;
  state.counters["centres"] = static_cast<double>(st.centres);
  state.counters["fallbacks"] = static_cast<double>(st.fallbacks);
  state.counters["factored"] = static_cast<double>(st.factored - before.factored) / steps;
  state.counters["gmres_iterations"] =
      static_cast<double>(st.iterations - before.iterations) / std::max(1.0, steps);
}
void BM_FastStep(benchmark::State& state) {
  FastStep(state, true);
}
BENCHMARK(BM_FastStep)->Unit(benchmark::kMillisecond)->MinTime(2.0);
void BM_FastStepFactored(benchmark::State& state) {
  FastStep(state, false);
}
BENCHMARK(BM_FastStepFactored)->Unit(benchmark::kMillisecond)->MinTime(2.0);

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
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
  scene.electrodes.push_back({"a", Vec2(-0.15, 0.0), 0.005, 1.0, {}});
  scene.electrodes.push_back({"b", Vec2(0.15, 0.0), 0.005, -1.0, {}});
  electric::ElectricMeshing m;
  m.scene_element_m = 0.05;
  m.electrode_element_m = 2 * kPi * 0.005 / 128;
  int elements = 0;
  for (auto _ : state) {
    const bem::Mesh mesh = electric::BuildSceneMesh(scene, m);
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
  const auto ff = reporter.times.find("BM_FastStepFactored");
  if (f != reporter.times.end() && ff != reporter.times.end()) {
    std::fprintf(ratio_out, "per-step: fast %.3f ms, factoring every step %.3f ms (%.2fx)\n",
                 f->second, ff->second, ff->second / f->second);
  }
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
