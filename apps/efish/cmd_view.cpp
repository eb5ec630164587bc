// `efish view RUN_DIR`: a run in the browser (docs/viewer.md); `--view` of `efish run` and
// `efish serve swim|all`: the same page, live.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/stop_signals.h"
#include "efish/viewer/frames.h"
#include "efish/viewer/server.h"
#include "plots.h"
#include "view.h"

extern char** environ;

namespace efish::cli {

namespace {

std::filesystem::path ViewerAssets() {
  return DataDir("EFISH_VIEWER_DIR", "viewer", EFISH_VIEWER_DIR);
}

void PrintUrl(const viewer::ViewServer& server) {
  std::printf("efish view: %s\n", server.url().c_str());
  std::fflush(stdout);
}

// `t=12.5` -> 12.5.
double SnapshotTime(const std::string& spec) {
  const std::string prefix = "t=";
  char* end = nullptr;
  const std::string num = spec.rfind(prefix, 0) == 0 ? spec.substr(prefix.size()) : "";
  const double t = std::strtod(num.c_str(), &end);
  if (num.empty() || end != num.c_str() + num.size() || !std::isfinite(t) || t < 0)
    throw InputError("--snapshot " + spec + ": expected t=SECONDS (e.g. t=12.5), SECONDS >= 0");
  return t;
}

// Renders the page at `url` in headless Chromium into `png` (written whole or not at all).
void Screenshot(const std::string& url, const std::filesystem::path& png, int width, int height) {
  const char* env = std::getenv("EFISH_CHROMIUM");
  const std::string chromium = env ? env : "/usr/bin/chromium";
  if (access(chromium.c_str(), X_OK) != 0)
    throw InputError("--snapshot: no Chromium at " + chromium +
                     " (scripts/install-deps.sh installs Debian's chromium; EFISH_CHROMIUM "
                     "names another)");
  const std::filesystem::path tmp = png.string() + ".part.png";
  std::filesystem::remove(tmp);
  const std::string profile =
      (std::filesystem::temp_directory_path() / ("efish-view-" + std::to_string(getpid())))
          .string();
  std::vector<std::string> args = {
      chromium,
      "--headless",
      "--no-sandbox",
      "--disable-background-networking",
      "--disable-gpu",
      "--enable-unsafe-swiftshader",
      "--hide-scrollbars",
      "--no-first-run",
      "--user-data-dir=" + profile,
      "--window-size=" + std::to_string(width) + "," + std::to_string(height),
      "--virtual-time-budget=30000",
      "--screenshot=" + tmp.string(),
      url};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, chromium.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw InputError("--snapshot: cannot start " + chromium);
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120)) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      std::filesystem::remove_all(profile);
      throw InputError("--snapshot: Chromium did not finish within 120 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::error_code ec;
  std::filesystem::remove_all(profile, ec);
  char magic[8] = {};
  std::ifstream(tmp, std::ios::binary).read(magic, 8);
  if (std::string(magic + 1, 3) != "PNG")
    throw InputError("--snapshot: Chromium (" + chromium + ", status " + std::to_string(status) +
                     ") wrote no picture");
  std::filesystem::rename(tmp, png);
}

}  // namespace

LiveView::LiveView(const scenario::Scenario& s, int port)
    : frames_(std::make_unique<viewer::Frames>(s)),
      server_(std::make_unique<viewer::ViewServer>(ViewerAssets(), port)) {
  server_->ExpectLive();
  PrintUrl(*server_);
}

LiveView::~LiveView() = default;

sim::RowCallback LiveView::Callback() {
  return [this](const CsvTable& series) {
    if (frames_) {  // the scene drawn before the run; the frames' columns are the series' own
      frames_->BindColumns(series.columns(), "the run's time series");
      server_->StartLive(std::move(*frames_));
      frames_.reset();
    }
    server_->Publish(series);
  };
}

void LiveView::End(const std::filesystem::path& summary_json) {
  nlohmann::json summary = nlohmann::json::object();
  std::ifstream in(summary_json);
  if (in) summary = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (summary.is_discarded()) summary = nlohmann::json::object();
  server_->EndLive(summary);
  server_->WaitForStreams(2.0);  // the open pages get the last frames and the end
}

void AddView(CLI::App& app) {
  struct Args {
    std::string run;
    int port = kDefaultViewPort;
    std::string field;
    std::string snapshot;
    std::string out;
    std::string size = "1280x800";
    std::string layer = "phi";
    std::string scene = "top";
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "view",
      "See a run in the browser: serves a page on 127.0.0.1 that replays RUN_DIR (the robot's "
      "outline, its path, contacts, the currents and the control variables; a 3-D view of a 3-D "
      "run) (docs/viewer.md)");
  cmd->add_option("run", a->run, "A run's output folder (efish run --out DIR)")->required();
  cmd->add_option("--port", a->port, "Port on 127.0.0.1 (0: any free port)")->capture_default_str();
  cmd->add_option("--field", a->field,
                  "A field map to draw under the robot (efish currents --field ... --out DIR "
                  "writes DIR/field.csv; default: RUN_DIR/field.csv when there is one)");
  cmd->add_option("--snapshot", a->snapshot,
                  "Render the page at t=SECONDS headless to a PNG (--out) and exit");
  cmd->add_option("--out", a->out, "The snapshot's PNG file");
  cmd->add_option("--size", a->size, "The snapshot's size in pixels, WIDTHxHEIGHT")
      ->capture_default_str();
  cmd->add_option("--layer", a->layer, "The snapshot's field layer when there is a field map")
      ->check(CLI::IsMember({"phi", "E", "none"}))
      ->capture_default_str();
  cmd->add_option("--scene", a->scene,
                  "The snapshot's scene view: top, or 3d (a 3-D run's orbit view)")
      ->check(CLI::IsMember({"top", "3d"}))
      ->capture_default_str();
  cmd->callback([a] {
    const std::filesystem::path dir(a->run);
    std::filesystem::path field = a->field;
    std::error_code ec;
    if (field.empty() && std::filesystem::is_regular_file(dir / "field.csv", ec))
      field = dir / "field.csv";
    double t = 0;
    int width = 0, height = 0;
    if (!a->snapshot.empty()) {
      t = SnapshotTime(a->snapshot);
      if (a->out.empty()) throw InputError("--snapshot needs --out FILE.png");
      char x = 0;
      char rest = 0;
      if (std::sscanf(a->size.c_str(), "%d%c%d%c", &width, &x, &height, &rest) != 3 || x != 'x' ||
          width < 200 || height < 200 || width > 8000 || height > 8000)
        throw InputError("--size " + a->size + ": expected WIDTHxHEIGHT, 200 to 8000 each");
      const auto parent = std::filesystem::absolute(a->out).parent_path();
      if (!std::filesystem::is_directory(parent, ec))
        throw InputError("--out " + a->out + ": no folder " + parent.string());
    } else if (!a->out.empty()) {
      throw InputError("--out " + a->out + ": only with --snapshot");
    }
    const nlohmann::json run = viewer::LoadRun(dir, field);
    if (!a->snapshot.empty()) {
      viewer::ViewServer server(ViewerAssets(), 0);
      server.ServeRun(run);
      if (a->scene == "3d" && run.at("model") != "3d")
        throw InputError("--scene 3d: " + a->run + " is a 2-D run (the 3-D view draws 3-D runs)");
      char query[128];
      std::snprintf(query, sizeof query, "?t=%.6g&snapshot=1&field=%s&view=%s", t, a->layer.c_str(),
                    a->scene.c_str());
      Screenshot(server.url() + query, a->out, width, height);
      std::printf("efish view: %s at t = %g s -> %s\n", a->run.c_str(), t, a->out.c_str());
      return;
    }
    viewer::ViewServer server(ViewerAssets(), a->port);
    server.ServeRun(run);
    const StopSignals signals;
    PrintUrl(server);
    std::fprintf(stderr, "efish view: serving %s (%zu ticks); Ctrl-C stops\n", a->run.c_str(),
                 run.at("outlines").size());
    while (!StopSignals::Caught()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const int sig = StopSignals::Caught();
    throw Interrupted(sig, std::string("view stopped by ") + StopSignals::Name(sig));
  });
}

}  // namespace efish::cli
