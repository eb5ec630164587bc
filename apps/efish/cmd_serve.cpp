// `efish serve swim|electric|control|all`: the paper's three programs over ZeroMQ
// (docs/protocol.md).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/progress.h"
#include "efish/net/services.h"
#include "efish/studies/run_outputs.h"
#include "plots.h"
#include "view.h"

extern char** environ;

namespace efish::cli {

namespace {

struct ServeArgs {
  std::string scenario;
  std::string out = "out/serve";
  std::vector<std::string> overrides;
  bool no_plot = false;
  bool keep_peers = false;
  std::string free_space_out;
  bool view = false;
  int port = kDefaultViewPort;
};

CLI::App* AddService(CLI::App& serve, const std::string& name, const std::string& help,
                     std::shared_ptr<ServeArgs> a) {
  auto* cmd = serve.add_subcommand(name, help);
  cmd->add_option("scenario", a->scenario,
                  "Scenario file (YAML); the `network` section sets "
                  "endpoints, clock, timeouts")
      ->required();
  cmd->add_option("--set", a->overrides, "Override a scenario key: key.path=value (repeatable)");
  return cmd;
}

// The options of the programs that write a run's outputs (swim, all).
void AddOutputOptions(CLI::App* cmd, ServeArgs& a) {
  cmd->add_option("--out", a.out, "Output folder")->capture_default_str();
  cmd->add_flag("--no-plot", a.no_plot, "Do not draw the PNG figures");
  cmd->add_flag("--view", a.view,
                "Show the run live in the browser (prints the page's address; docs/viewer.md)");
  cmd->add_option("--port", a.port, "--view: port on 127.0.0.1 (0: any free port)")
      ->capture_default_str();
}

nlohmann::json NetworkSummary(const scenario::Scenario& s, const net::NetworkStats& n) {
  return {{"mode", "networked"},
          {"network",
           {{"protocol_version", 1},
            {"clock", n.clock},
            {"ticks", n.ticks},
            {"missed_deadlines", n.missed_deadlines},
            {"missed_fraction", n.ticks > 0 ? double(n.missed_deadlines) / n.ticks : 0.0},
            {"max_lateness_ms", n.max_lateness_ms},
            {"latency_p50_ms", n.latency_p50_ms},
            {"latency_p99_ms", n.latency_p99_ms},
            {"latency_max_ms", n.latency_max_ms},
            {"swim_endpoint", s.network.swim_endpoint},
            {"electric_endpoint", s.network.electric_endpoint},
            {"control_endpoint", s.network.control_endpoint}}}};
}

int RunSwim(const scenario::Scenario& s, const ServeArgs& a, bool shutdown_peers) {
  std::unique_ptr<LiveView> view;
  if (a.view) view = std::make_unique<LiveView>(s, a.port);
  Progress progress("efish serve swim " + s.name, s.simulation.duration_s);
  const net::SwimRun run = net::ServeSwim(
      s, [&](double t) { progress.Update(t); }, shutdown_peers,
      view ? view->Callback() : sim::RowCallback{});
  progress.Finish();
  run.net.per_tick.Save(std::filesystem::path(a.out) / "network.csv");
  nlohmann::json extra = NetworkSummary(s, run.net);
  // A run that ended by itself gets what `efish run` adds (a signal or a lost peer: not worth
  // another solve before the outputs are written).
  if (run.exit_status == 0) extra.update(studies::CurrentsErrorEstimateJson(s));
  studies::WriteRunOutputs(s, a.out, run.result, extra);
  if (view) view->End(std::filesystem::path(a.out) / "summary.json");
  if (!a.no_plot && run.result.series.rows() > 1) RunPlotScript("plot_run.py", {a.out});
  if (!a.no_plot && run.net.per_tick.rows() > 1) RunPlotScript("plot_network.py", {a.out});
  const auto& n = run.net;
  std::printf("network (%s): %ld ticks, %ld missed deadlines, latency p50 %.2f ms, p99 %.2f ms\n",
              n.clock.c_str(), n.ticks, n.missed_deadlines, n.latency_p50_ms, n.latency_p99_ms);
  return run.exit_status;
}

pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& x : args) argv.push_back(const_cast<char*>(x.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), environ) != 0) {
    throw InputError("efish serve all: cannot start '" + args[1] + " " + args[2] + "'");
  }
  return pid;
}

// Waits for a child up to `grace`, then asks it to stop (SIGTERM), then kills it.
int Reap(pid_t pid, std::chrono::milliseconds grace) {
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  bool termed = false;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r < 0) return 0;
    const auto waited = std::chrono::steady_clock::now() - t0;
    if (!termed && waited > grace) {
      kill(pid, SIGTERM);
      termed = true;
    } else if (waited > 3 * grace) {
      kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

void AddServe(CLI::App& app) {
  auto* serve = app.add_subcommand(
      "serve",
      "Run the networked framework: the swimming, electric and sensorimotor programs as "
      "ZeroMQ services (docs/protocol.md)");
  serve->require_subcommand(1);

  auto sw = std::make_shared<ServeArgs>();
  auto* swim = AddService(*serve, "swim",
                          "The swimming service: owns simulated time, asks the electric and "
                          "control services at every sensor tick, writes the run's outputs",
                          sw);
  AddOutputOptions(swim, *sw);
  swim->add_flag("--keep-peers", sw->keep_peers,
                 "Do not send `shutdown` to the other services at the end");
  swim->callback([sw] {
    const scenario::Scenario s = scenario::LoadScenario(sw->scenario, sw->overrides);
    scenario::CheckModelKeys(s, sw->scenario);
    studies::CheckRunFolderKeepsInput(sw->scenario, sw->out);
    net::InstallStopSignals();
    ExitStatus() = RunSwim(s, *sw, !sw->keep_peers);
  });

  auto el = std::make_shared<ServeArgs>();
  auto* electric = AddService(*serve, "electric",
                              "The electric service: BEM currents for each body it is sent", el);
  electric->callback([el] {
    const scenario::Scenario s = scenario::LoadScenario(el->scenario, el->overrides);
    scenario::CheckModelKeys(s, el->scenario);
    net::InstallStopSignals();
    ExitStatus() = net::ServeElectric(s);
  });

  auto co = std::make_shared<ServeArgs>();
  auto* control = AddService(*serve, "control",
                             "The sensorimotor service: period means, correction, avoidance "
                             "law; answers each tick with the gait command",
                             co);
  control->add_option("--free-space-out", co->free_space_out,
                      "Save the free-space table built at start-up (CSV)");
  control->callback([co] {
    const scenario::Scenario s = scenario::LoadScenario(co->scenario, co->overrides);
    scenario::CheckModelKeys(s, co->scenario);
    net::InstallStopSignals();
    ExitStatus() = net::ServeControl(s, co->free_space_out);
  });

  auto al = std::make_shared<ServeArgs>();
  auto* all = AddService(*serve, "all",
                         "Start the electric and control services as child processes on "
                         "loopback and run the swimming service here",
                         al);
  AddOutputOptions(all, *al);
  all->callback([al] {
    const scenario::Scenario s =
        scenario::LoadScenario(al->scenario, al->overrides);  // fail here, not in a child
    scenario::CheckModelKeys(s, al->scenario);
    studies::CheckRunFolderKeepsInput(al->scenario, al->out);
    net::InstallStopSignals();
    std::vector<pid_t> children;
    for (const char* service : {"electric", "control"}) {
      std::vector<std::string> args = {"efish", "serve", service, al->scenario};
      for (const auto& o : al->overrides) args.insert(args.end(), {"--set", o});
      children.push_back(Spawn(args));
    }
    int status = 0;
    try {
      status = RunSwim(s, *al, /*shutdown_peers=*/true);
    } catch (...) {
      for (pid_t c : children) kill(c, SIGTERM);
      for (pid_t c : children) Reap(c, std::chrono::milliseconds(2000));
      throw;
    }
    for (pid_t c : children) {
      const int child = Reap(c, std::chrono::milliseconds(3000));
      if (child != 0 && status == 0) status = child;
    }
    ExitStatus() = status;
  });
}

}  // namespace efish::cli
