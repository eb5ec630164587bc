// The loopback HTTP server of `efish view` (docs/viewer.md): the page and its libraries, a
// finished run's data (GET /api/run) or a live run's frames as Server-Sent Events
// (GET /api/live). The run publishes each tick without ever waiting: the server keeps the last
// rows in a bounded ring (a slow browser loses the oldest, counted as dropped), and each
// browser's stream, in the server's own threads, sends at most 5 events a second of at most 25
// rows each (a faster run's rows are thinned evenly, the newest always sent).
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "efish/core/io.h"
#include "efish/viewer/frames.h"

namespace efish::viewer {

/// The page's files as the build lays them out (index.html, viewer.js, vendor/...): InputError
/// naming the folder and the first missing file when they are not all there.
void CheckAssets(const std::filesystem::path& assets);

class ViewServer {
 public:
  /// Serves `assets` on 127.0.0.1:`port` (0: a free port the system chooses). InputError naming
  /// the port when it cannot listen there (in use, or not allowed).
  ViewServer(const std::filesystem::path& assets, int port);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const;
  /// http://127.0.0.1:PORT/
  std::string url() const;

  /// Replay: GET /api/run answers `run` (LoadRun's JSON).
  void ServeRun(const nlohmann::json& run);

  /// Live from now on: GET /api/live opens and waits for StartLive (a run not at its first tick).
  void ExpectLive();
  /// Live: GET /api/live streams `header` (event `header`: Frames::Header()), then frames.
  void StartLive(Frames frames);
  /// The last row of `series` (a time series with the columns StartLive's frames were made
  /// for). Never blocks on a browser: a copy into the ring under a short lock.
  void Publish(const CsvTable& series);
  /// The run is over: each stream sends its last frames and an `end` event with `summary`.
  void EndLive(const nlohmann::json& summary);
  /// Waits (up to `timeout_s`) until every open stream has sent its `end` event.
  void WaitForStreams(double timeout_s);

  struct Stats {
    long published = 0;  ///< rows published
    long sent = 0;       ///< rows sent, summed over streams
    long dropped = 0;    ///< rows a stream lost (the ring moved on before it sent them)
    long thinned = 0;    ///< rows left out of an event that had more than it sends
    int streams = 0;     ///< streams open now
  };
  Stats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish::viewer
