#include "efish/sim/coupled_loop.h"

#include <array>
#include <bit>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <future>
#include <mutex>
#include <thread>
#include <utility>

#include "efish/core/threads.h"

namespace efish::sim {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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

class SequentialElectric : public ElectricLink {
 public:
  explicit SequentialElectric(ElectricPart& part) : part_(part) {}
  std::optional<ElectricSample> Exchange(const BodySample& body,
                                         const CoresFree& cores_free) override {
    return part_.Solve(body, cores_free);
  }

 private:
  ElectricPart& part_;
};

class PipelinedElectric : public ElectricLink {
 public:
  explicit PipelinedElectric(ElectricPart& part) : part_(part) {}
  ~PipelinedElectric() override { Finish(); }
  std::optional<ElectricSample> Exchange(const BodySample& body, const CoresFree&) override {
    std::optional<ElectricSample> solved;
    if (pending_.valid()) {
      const auto w0 = std::chrono::steady_clock::now();
      solved = pending_.get();
      wait_s_ += SecondsSince(w0);
    }
    pending_ = worker_.Submit([this, b = body] { return part_.Solve(b); });
    return solved;
  }
  void Finish() override {
    if (pending_.valid()) pending_.wait();  // the last solve's currents are not used
  }
  double wait_s() const override { return wait_s_; }

 private:
  ElectricPart& part_;
  Worker worker_;
  std::future<ElectricSample> pending_;
  double wait_s_ = 0.0;
};

class LocalControl : public ControlLink {
 public:
  explicit LocalControl(ControlPart& part) : part_(part) {}
  ControlReport Update(const BodySample& body, const control::GaitCommand&,
                       const ElectricSample* solved) override {
    return part_.Update(body.t_s, solved);
  }

 private:
  ControlPart& part_;
};

// The same gait command to the last bit (0.0 and -0.0 differ).
bool SameBits(const control::GaitCommand& a, const control::GaitCommand& b) {
  auto bits = [](const control::GaitCommand& c) {
    return std::array{
        std::bit_cast<std::uint64_t>(c.amplitude_rad), std::bit_cast<std::uint64_t>(c.frequency_hz),
        std::bit_cast<std::uint64_t>(c.wave_number), std::bit_cast<std::uint64_t>(c.curvature_rad)};
  };
  return bits(a) == bits(b);
}

}  // namespace

// The tick's period integrated on the shadow in a worker thread, from the tick's state and the
// command the CPG follows, once the electric solve goes on alone. The worker is a background
// thread (BecomeBackgroundThread, core/threads.h): it runs where a core would idle, and the loop
// never waits for it; on a busy machine it may not run at all, and the loop integrates every
// period.
class CoupledLoop::MotionAhead {
 public:
  MotionAhead(SwimPart& shadow, bool wait) : wait_(wait), shadow_(shadow) {
    worker_.Submit([] { BecomeBackgroundThread(); }).wait();
  }
  ~MotionAhead() {
    if (job_.valid()) job_.wait();
  }
  /// Starts the tick's period, unless the worker is still on an earlier one (not taken) and
  /// the loop does not wait.
  void Start(const SwimPart& swim) {
    if (job_.valid() && !wait_ && !Ready()) return;
    if (job_.valid()) job_.wait();
    shadow_.CopyMotionFrom(swim);
    command_ = swim.command();
    job_ = worker_.Submit([this] { return shadow_.Advance(); });
    started_ = true;
  }
  /// After the tick's command is set: the shadow's period if one
  /// was started at this tick on that command and is done (`swim` then takes its motion);
  /// nothing otherwise, or if it threw (`swim` integrates the period itself, and meets the same
  /// error).
  std::optional<bool> Take(SwimPart& swim) {
    const bool started = std::exchange(started_, false);  // a period of an earlier tick: stale
    if (!started || !SameBits(command_, swim.command()) || !(wait_ || Ready())) {
      return std::nullopt;
    }
    try {
      const bool more = job_.get();
      swim.CopyMotionFrom(shadow_);
      return more;
    } catch (...) {
      return std::nullopt;
    }
  }

 private:
  bool Ready() const { return job_.wait_for(std::chrono::seconds(0)) == std::future_status::ready; }
  const bool wait_;
  SwimPart& shadow_;
  bool started_ = false;
  control::GaitCommand command_;
  std::future<bool> job_;
  Worker worker_;  // last: its thread ends before the shadow's job state goes
};

std::unique_ptr<ElectricLink> LocalElectricLink(ElectricPart& part, int pipeline_depth) {
  if (pipeline_depth > 0) return std::make_unique<PipelinedElectric>(part);
  return std::make_unique<SequentialElectric>(part);
}

std::unique_ptr<ControlLink> LocalControlLink(ControlPart& part) {
  return std::make_unique<LocalControl>(part);
}

CoupledLoop::CoupledLoop(SwimPart& swim, ElectricLink& electric, ControlLink& control,
                         SwimPart* shadow, bool wait_for_shadow)
    : swim_(swim),
      electric_(electric),
      control_(control),
      ahead_(shadow ? std::make_unique<MotionAhead>(*shadow, wait_for_shadow) : nullptr) {}

CoupledLoop::~CoupledLoop() = default;

void CoupledLoop::Run(const LoopHooks& hooks) {
  for (;;) {
    if (hooks.before_tick && !hooks.before_tick()) break;
    const SwimPart::Tick tick = swim_.BeginTick();
    if (tick.run_ended) break;
    TickInfo info;
    info.body = swim_.Body();
    const auto x0 = std::chrono::steady_clock::now();
    std::optional<ElectricSample> solved;
    // The period is integrated ahead while the solve goes on alone (a solve that never says
    // so, or no solve: the loop integrates the period itself, below).
    const CoresFree start_ahead =
        ahead_ ? CoresFree([this] { ahead_->Start(swim_); }) : CoresFree();
    solved = electric_.Exchange(info.body, start_ahead);
    if (solved) {
      ++solves_;
      elements_ = std::max(elements_, solved->elements);
      electric_time_s_ += solved->solve_s;
      info.solve_s = solved->solve_s;
    }
    const ControlReport report =
        control_.Update(info.body, swim_.command(), solved ? &*solved : nullptr);
    info.exchange_s = SecondsSince(x0);
    swim_.EndTick(tick, report);
    if (hooks.progress) hooks.progress(info.body.t_s);
    if (hooks.recorded) hooks.recorded(swim_.series());
    const std::optional<bool> ahead = ahead_ ? ahead_->Take(swim_) : std::nullopt;
    if (ahead) ++periods_ahead_;
    info.more = ahead ? *ahead : swim_.Advance();
    if (hooks.after_tick) hooks.after_tick(info);
    if (!info.more) break;
  }
  electric_.Finish();
}

SimulationResult CoupledLoop::Result() const {
  SimulationResult r = swim_.Result();
  r.electric_solves = solves_;
  r.elements = elements_;
  r.electric_time_s = electric_time_s_;
  r.electric_wait_s = electric_.wait_s();
  return r;
}

}  // namespace efish::sim
