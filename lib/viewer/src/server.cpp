#include "efish/viewer/server.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <unistd.h>

#include "efish/core/error.h"

namespace efish::viewer {

namespace {

// The page's files; vendor/ holds the npm libraries the build copies (apps/efish/viewer).
constexpr const char* kAssetFiles[] = {"index.html",
                                       "viewer.js",
                                       "viewer.css",
                                       "vendor/three/three.module.js",
                                       "vendor/three/three.core.js",
                                       "vendor/three/addons/controls/OrbitControls.js",
                                       "vendor/uplot/uPlot.iife.min.js",
                                       "vendor/uplot/uPlot.min.css"};

constexpr std::size_t kRingRows = 4096;  // ~200 s of a 20 Hz run for a browser that joins late
// At most 5 events a second, each with at most 25 rows (evenly spread, the newest among them):
// the page redraws at each event, and a page on the run's machine takes its cores from the run
// (a run 50x faster than real time records 1000 rows a wall second; docs/viewer.md).
constexpr auto kEventPeriod = std::chrono::milliseconds(200);
constexpr std::size_t kRowsPerEvent = 25;

std::string Event(const char* name, const nlohmann::json& data) {
  return std::string("event: ") + name + "\ndata: " + data.dump() + "\n\n";
}

}  // namespace

void CheckAssets(const std::filesystem::path& assets) {
  std::error_code ec;
  for (const char* f : kAssetFiles) {
    if (!std::filesystem::is_regular_file(assets / f, ec))
      throw InputError(assets.string() + ": the viewer's page is incomplete: no " + f +
                       " (scripts/install-deps.sh installs the page's libraries from npm; then "
                       "rebuild)");
  }
}

struct ViewServer::Impl {
  httplib::Server http;
  std::thread thread;
  int port = 0;

  mutable std::mutex mu;
  std::condition_variable cv;
  std::optional<std::string> run_json;  // replay
  bool live = false;                    // live: /api/live streams (the frames may come later)
  std::optional<Frames> frames;         // live, from the first row on
  std::string header_event;
  struct Row {
    long seq;
    std::vector<double> values;
  };
  std::deque<Row> ring;
  long seq = 0;  // of the last row published
  bool ended = false, stopping = false;
  std::string end_event;
  Stats stats;

  // One browser's stream: the next event to write. Returns false when the stream is over.
  struct Stream {
    bool retry_sent = false;
    bool header_sent = false;
    long last = 0;  // last row sent
    bool done = false;
  };
  bool Next(Stream& st, httplib::DataSink& sink) {
    std::string out;
    // The rows this event sends, copied under the lock; their JSON is made after it, so that the
    // run's Publish never waits for it.
    std::vector<std::vector<double>> picked;
    long dropped = 0;
    {
      std::unique_lock lock(mu);
      if (!st.header_sent && !frames) {  // the run has not recorded its first tick yet
        cv.wait_for(lock, std::chrono::milliseconds(500),
                    [&] { return stopping || ended || frames.has_value(); });
        if (stopping) return false;
        if (ended && !frames) {
          out = end_event;
          st.done = true;
        } else {
          out = ": waiting for the first tick\n\n";
        }
      } else if (!st.header_sent) {
        st.header_sent = true;
        out = header_event;
      } else {
        cv.wait_for(lock, std::chrono::milliseconds(500),
                    [&] { return stopping || ended || seq > st.last; });
        if (stopping) return false;
        if (seq > st.last && !ring.empty()) {
          // The rows since the last event, thinned to kRowsPerEvent from the newest back.
          const long first = std::max(st.last + 1, ring.front().seq);
          stats.dropped += first - (st.last + 1);
          const std::size_t count = static_cast<std::size_t>(seq - first + 1);
          const std::size_t stride = (count + kRowsPerEvent - 1) / kRowsPerEvent;
          for (std::size_t k = 0; k < count; k += stride)
            picked.push_back(ring[ring.size() - 1 - k].values);
          stats.sent += static_cast<long>(picked.size());
          stats.thinned += static_cast<long>(count - picked.size());
          dropped = stats.dropped;
          st.last = seq;
        } else if (ended) {
          out = end_event;
          st.done = true;
        } else {
          out = ": idle\n\n";  // a comment: finds a browser gone
        }
      }
    }
    if (!picked.empty()) {  // newest first in `picked`; the event lists them in time order
      nlohmann::json rows = nlohmann::json::array();
      for (auto it = picked.rbegin(); it != picked.rend(); ++it)
        rows.push_back(frames->Traces(*it));
      const Frames::Frame f = frames->Outline(picked.front());
      out = Event("frame", {{"rows", std::move(rows)},
                            {"outline", f.outline},
                            {"tags", f.tags},
                            {"contact", f.contact},
                            {"dropped", dropped}});
    }
    if (!st.retry_sent) {  // a page left open reconnects this soon to the next run on the port
      out = "retry: 300\n\n" + out;
      st.retry_sent = true;
    }
    if (!sink.write(out.data(), out.size())) return false;
    if (st.done) {
      sink.done();
      return true;
    }
    std::this_thread::sleep_for(kEventPeriod);
    return true;
  }
};

ViewServer::ViewServer(const std::filesystem::path& assets, int port)
    : impl_(std::make_unique<Impl>()) {
  CheckAssets(assets);
  Impl& m = *impl_;
  m.http.set_mount_point("/", assets.string());
  m.http.set_file_extension_and_mimetype_mapping("js", "text/javascript");
  m.http.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
  m.http.Get("/api/mode", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(impl_->mu);
    const char* mode = impl_->live ? "live" : impl_->run_json ? "replay" : "none";
    res.set_content(nlohmann::json{{"mode", mode}}.dump(), "application/json");
  });
  m.http.Get("/api/run", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(impl_->mu);
    if (!impl_->run_json) {
      res.status = 404;
      res.set_content("{\"error\": \"no finished run here (a live run: /api/live)\"}",
                      "application/json");
      return;
    }
    res.set_content(*impl_->run_json, "application/json");
  });
  m.http.Get("/api/live", [this](const httplib::Request&, httplib::Response& res) {
    {
      std::lock_guard lock(impl_->mu);
      if (!impl_->live) {
        res.status = 404;
        res.set_content("no live run here", "text/plain");
        return;
      }
      if (impl_->ended) {  // the run is over: a page reconnecting waits for the next one
        res.status = 204;  // (Server-Sent Events: do not reconnect to this server)
        return;
      }
      ++impl_->stats.streams;
    }
    res.set_header("Cache-Control", "no-cache");
    auto stream = std::make_shared<Impl::Stream>();
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, stream](std::size_t, httplib::DataSink& sink) { return impl_->Next(*stream, sink); },
        [this](bool) {
          {
            std::lock_guard lock(impl_->mu);
            --impl_->stats.streams;
          }
          impl_->cv.notify_all();
        });
  });

  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second server binds a
  // port already in use and shares it silently.
  m.http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  if (port == 0) {
    m.port = m.http.bind_to_any_port("127.0.0.1");
    if (m.port < 0) throw InputError("--port 0: no free port on 127.0.0.1");
  } else {
    if (port < 0 || port > 65535)
      throw InputError("--port " + std::to_string(port) + ": not a port (0 to 65535)");
    if (!m.http.bind_to_port("127.0.0.1", port))
      throw InputError("--port " + std::to_string(port) +
                       ": cannot listen on 127.0.0.1 (in use by another program?); choose "
                       "another, or --port 0 for any free one");
    m.port = port;
  }
  m.thread = std::thread([this] { impl_->http.listen_after_bind(); });
  // Ready before the address is printed (and before a stop(), which a server not yet running
  // would ignore).
  while (!m.http.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

ViewServer::~ViewServer() {
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.mu);
    m.stopping = true;
  }
  m.cv.notify_all();
  m.http.stop();
  if (m.thread.joinable()) m.thread.join();
}

int ViewServer::port() const {
  return impl_->port;
}

std::string ViewServer::url() const {
  return "http://127.0.0.1:" + std::to_string(impl_->port) + "/";
}

void ViewServer::ServeRun(const nlohmann::json& run) {
  std::string text = run.dump();
  std::lock_guard lock(impl_->mu);
  impl_->run_json = std::move(text);
}

void ViewServer::ExpectLive() {
  std::lock_guard lock(impl_->mu);
  impl_->live = true;
}

void ViewServer::StartLive(Frames frames) {
  {
    std::lock_guard lock(impl_->mu);
    impl_->live = true;
    // The run's identity: a page left open reconnects to the server of a run it has seen end
    // (during the run's last seconds) and must know it from the next run.
    nlohmann::json header = frames.Header();
    header["run_id"] = std::to_string(getpid()) + "-" +
                       std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
    impl_->header_event = Event("header", header);
    impl_->frames.emplace(std::move(frames));
  }
  impl_->cv.notify_all();
}

void ViewServer::Publish(const CsvTable& series) {
  if (series.rows() == 0) return;
  const std::span<const double> row = series.Row(series.rows() - 1);
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.mu);
    if (!m.frames) return;
    if (m.ring.size() == kRingRows) {
      Impl::Row old = std::move(m.ring.front());  // reuse its storage
      m.ring.pop_front();
      old.values.assign(row.begin(), row.end());
      old.seq = ++m.seq;
      m.ring.push_back(std::move(old));
    } else {
      m.ring.push_back({++m.seq, std::vector<double>(row.begin(), row.end())});
    }
    ++m.stats.published;
  }
  m.cv.notify_all();
}

void ViewServer::EndLive(const nlohmann::json& summary) {
  {
    std::lock_guard lock(impl_->mu);
    impl_->end_event = Event("end", summary);
    impl_->ended = true;
  }
  impl_->cv.notify_all();
}

void ViewServer::WaitForStreams(double timeout_s) {
  std::unique_lock lock(impl_->mu);
  impl_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                     [&] { return impl_->stats.streams == 0; });
}

ViewServer::Stats ViewServer::stats() const {
  std::lock_guard lock(impl_->mu);
  return impl_->stats;
}

}  // namespace efish::viewer
