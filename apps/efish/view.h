// The live viewer of `efish run --view` and `efish serve swim|all --view` (docs/viewer.md).
#pragma once

#include <filesystem>
#include <memory>

#include "efish/scenario/scenario.h"
#include "efish/sim/simulator.h"
#include "efish/viewer/server.h"

namespace efish::cli {

/// The default port of `efish view` and `--view`.
inline constexpr int kDefaultViewPort = 8710;

/// Serves the page for a run that is about to start and prints its address; the run's rows are
/// published through Callback() (never waiting on a browser).
class LiveView {
 public:
  LiveView(const scenario::Scenario& scenario, int port);
  ~LiveView();
  sim::RowCallback Callback();
  /// The run is over: sends `summary_json`'s content to the open pages, waits briefly for them.
  void End(const std::filesystem::path& summary_json);

 private:
  std::unique_ptr<viewer::Frames> frames_;  // until the first row
  std::unique_ptr<viewer::ViewServer> server_;
};

}  // namespace efish::cli
