#include "efish/sim/simulator.h"

#include <chrono>
#include <condition_variable>
#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <thread>

namespace efish {

namespace {

// One persistent worker thread (so that the OpenMP team inside the electric solve is created
// once, not at every solve as a fresh std::async thread would).
class Worker {
 public:
  Worker() : thread_([this] { Loop(); }) {}
  ~Worker() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  template <class F>
  auto Submit(F f) -> std::future<decltype(f())> {
    auto task = std::make_shared<std::packaged_task<decltype(f())()>>(std::move(f));
    auto fut = task->get_future();
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_ = [task] { (*task)(); };
    }
    cv_.notify_all();
    return fut;
  }

 private:
  void Loop() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [this] { return stop_ || job_; });
        if (stop_ && !job_) return;
        job = std::move(job_);
        job_ = nullptr;
      }
      job();
    }
  }
  std::mutex mu_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace

struct Simulator::Impl {
  Impl(const Scenario& sc, const std::string& free_space_out)
      : scenario(sc), swim(sc), electric(sc), control(sc, free_space_out) {}
  Scenario scenario;
  SwimPart swim;
  ElectricPart electric;
  ControlPart control;
};

Simulator::Simulator(const Scenario& scenario, const std::string& free_space_out)
    : impl_(std::make_unique<Impl>(scenario, free_space_out)) {}

Simulator::~Simulator() = default;

SimulationResult Simulator::Run(const ProgressCallback& progress) {
  Impl& m = *impl_;
  const auto wall0 = std::chrono::steady_clock::now();
  m.swim.Reset();
  m.control.Reset();
  int solves = 0, elements = 0;
  double electric_time = 0.0, electric_wait = 0.0;
  auto count = [&](const ElectricSample& e) {
    ++solves;
    elements = std::max(elements, e.elements);
    electric_time += e.solve_s;
  };
  // Depth 0: solve now, use now. Depth 1: the solve of this tick's body runs in a worker thread
  // while the dynamics integrate the next electric period; its currents are used (with their
  // own time stamp) at the next tick.
  const int depth = m.scenario.electric.pipeline_depth;
  std::future<ElectricSample> pending;
  std::unique_ptr<Worker> worker = depth > 0 ? std::make_unique<Worker>() : nullptr;
  for (;;) {
    const SwimPart::Tick tick = m.swim.BeginTick();
    if (tick.left_tank) break;
    const BodySample body = m.swim.Body();
    std::optional<ElectricSample> solved;
    if (pending.valid()) {
      const auto w0 = std::chrono::steady_clock::now();
      solved = pending.get();
      electric_wait += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    }
    if (tick.contact.empty()) {
      if (depth == 0) {
        solved = m.electric.Solve(body);
      } else {
        pending = worker->Submit([&m, body] { return m.electric.Solve(body); });
      }
    }
    if (solved) count(*solved);
    const ControlReport report = m.control.Update(body.t_s, solved ? &*solved : nullptr);
    const bool stop = m.swim.EndTick(tick, report);
    if (progress) progress(body.t_s);
    if (stop || !m.swim.Advance()) break;
  }
  if (pending.valid()) pending.wait();  // the last solve's currents are not used
  SimulationResult res = m.swim.Result();
  res.electric_solves = solves;
  res.elements = elements;
  res.electric_time_s = electric_time;
  res.electric_wait_s = electric_wait;
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.realtime_factor = res.wall_time_s > 0 ? res.sim_time_s / res.wall_time_s : 0.0;
  return res;
}

}  // namespace efish
