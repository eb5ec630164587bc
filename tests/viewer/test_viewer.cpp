// The viewer's data and server (docs/viewer.md): the outline and contact marks it draws against
// the simulator's own run, bad run folders, the port, the live stream's bounded ring.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/scenario/mapping.h"
#include "efish/studies/run_outputs.h"
#include "efish/viewer/frames.h"
#include "efish/viewer/server.h"
// Last: its system headers (resolv.h) define macros that Eigen's names meet.
#include <httplib.h>

namespace efish::viewer {
namespace {

namespace fs = std::filesystem;

// A 20 s default run (its cylinder is brushed at 7 s), made once.
const fs::path& DefaultRun() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("efish_viewer_run_" + std::to_string(getpid()));
    // On the scenario's solid walls the body brushes the object at 7 s, so the page has contact
    // marks to draw (with contact: stop the run would end there).
    scenario::Scenario s = scenario::LoadScenario(
        fs::path(EFISH_SOURCE_DIR) / "scenarios/default.yaml", {"simulation.duration_s=20"});
    studies::RunScenario(s, d);
    return d;
  }();
  return dir;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

fs::path CopyOfRun(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  for (const char* f : {"summary.json", "timeseries.csv", "scenario.resolved.yaml", "scene.json"})
    fs::copy_file(DefaultRun() / f, d / f);
  return d;
}

double DistanceToPolygon(const std::vector<double>& flat, double x, double y) {
  double best = 1e9;
  const std::size_t n = flat.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const Vec2 a(flat[2 * i], flat[2 * i + 1]), b(flat[2 * j], flat[2 * j + 1]), p(x, y);
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

TEST(LoadRun, DrawsTheRobotAtTheRunsNoseAndMarksItsContactTicks) {
  const nlohmann::json run = LoadRun(DefaultRun(), {});
  const nlohmann::json summary = nlohmann::json::parse(ReadTextFile(DefaultRun() / "summary.json"));
  const CsvData csv = ParseCsv(ReadTextFile(DefaultRun() / "timeseries.csv"), "timeseries.csv");
  ASSERT_EQ(run.at("outlines").size(), csv.cells.size());
  const std::size_t ix = csv.Column("x_m", ""), iy = csv.Column("y_m", "");
  const double length =
      scenario::RobotGeometryOf(scenario::LoadScenario(DefaultRun() / "scenario.resolved.yaml", {}))
          .length_m;
  for (std::size_t k = 0; k < csv.cells.size(); k += 7) {
    const double x = std::stod(csv.cells[k][ix]), y = std::stod(csv.cells[k][iy]);
    const auto outline = run.at("outlines")[k].get<std::vector<double>>();
    // The nose tip is on the outline (vertices rounded to 0.1 mm), the tail within a length.
    EXPECT_LT(DistanceToPolygon(outline, x, y), 2e-4) << "tick " << k;
    double far = 0;
    for (std::size_t i = 0; i < outline.size(); i += 2)
      far = std::max(far, std::hypot(outline[i] - x, outline[i + 1] - y));
    EXPECT_LT(far, length + 1e-3);
    EXPECT_GT(far, 0.6 * length);
    EXPECT_EQ(run.at("tags")[k].get<std::string>().size(), outline.size() / 2);
    EXPECT_EQ(run.at("series").at("x_m")[k].get<double>(), x);
  }
  // The ticks the page marks as contact are the ticks the simulator counted.
  int marked = 0;
  for (const auto& c : run.at("contact")) marked += c.get<int>();
  EXPECT_GT(marked, 0);
  EXPECT_EQ(marked, summary.at("contact_ticks").get<int>());
  EXPECT_EQ(run.at("model"), "2d");
  EXPECT_EQ(run.at("summary").at("end_reason"), "time limit");
}

// scene.json's robot_outlines (the trajectory figure's bodies): once a second, on the nose.
TEST(RunOutputs, SceneHoldsTheRobotsOutlineOnceASecond) {
  const nlohmann::json scene = nlohmann::json::parse(ReadTextFile(DefaultRun() / "scene.json"));
  const nlohmann::json run = LoadRun(DefaultRun(), {});
  const auto& outlines = scene.at("robot_outlines");
  ASSERT_EQ(outlines.size(), 21u);  // t = 0, 1, ..., 20 s
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    EXPECT_NEAR(outlines[i].at("t_s").get<double>(), double(i), 1e-9);
    const std::size_t k = 20 * i;  // the tick at that time (20 Hz)
    std::vector<double> flat;
    for (const auto& v : outlines[i].at("vertices_m")) {
      flat.push_back(v[0].get<double>());
      flat.push_back(v[1].get<double>());
    }
    EXPECT_LT(DistanceToPolygon(flat, run.at("series").at("x_m")[k].get<double>(),
                                run.at("series").at("y_m")[k].get<double>()),
              1e-9);
  }
}

TEST(LoadRun, RefusesAFolderThatIsNotARun) {
  const fs::path empty =
      fs::temp_directory_path() / ("efish_viewer_empty_" + std::to_string(getpid()));
  fs::create_directories(empty);
  EXPECT_NE(MessageOf([&] { LoadRun(empty, {}); }).find("not a run's folder: no summary.json"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] { LoadRun(empty / "absent", {}); }).find("not a folder"),
            std::string::npos);
}

TEST(LoadRun, NamesTheFileLineAndColumnOfAMalformedTimeSeries) {
  const fs::path d = CopyOfRun("efish_viewer_bad_cell");
  std::string text = ReadTextFile(d / "timeseries.csv");
  // Line 5 (the fourth row): its x_m cell (the second) becomes "abc".
  std::size_t p = 0;
  for (int line = 1; line < 5; ++line) p = text.find('\n', p) + 1;
  const std::size_t c1 = text.find(',', p) + 1, c2 = text.find(',', c1);
  text.replace(c1, c2 - c1, "abc");
  std::ofstream(d / "timeseries.csv") << text;
  const std::string m = MessageOf([&] { LoadRun(d, {}); });
  EXPECT_NE(m.find("timeseries.csv:5: column 'x_m': 'abc' is not a finite number"),
            std::string::npos)
      << m;

  const fs::path d2 = CopyOfRun("efish_viewer_no_column");
  std::string t2 = ReadTextFile(d2 / "timeseries.csv");
  t2.replace(t2.find("c_h"), 3, "c_x");
  std::ofstream(d2 / "timeseries.csv") << t2;
  EXPECT_NE(MessageOf([&] { LoadRun(d2, {}); }).find("no column 'c_h'"), std::string::npos);

  // The summary's contact ticks must be a list of increasing times (a bad entry was skipped).
  const fs::path d3 = CopyOfRun("efish_viewer_bad_contacts");
  for (const char* bad : {"[1.0, \"x\"]", "[2.0, 1.0]", "3"}) {
    nlohmann::json s = nlohmann::json::parse(ReadTextFile(d3 / "summary.json"));
    s["contact_times_s"] = nlohmann::json::parse(bad);
    std::ofstream(d3 / "summary.json") << s.dump();
    EXPECT_NE(MessageOf([&] {
                LoadRun(d3, {});
              }).find("summary.json: contact_times_s: expected a list of increasing times"),
              std::string::npos)
        << bad;
  }

  std::ofstream(d2 / "summary.json") << "{\"end_reason\": ";
  EXPECT_NE(MessageOf([&] { LoadRun(d2, {}); }).find("summary.json: not JSON"), std::string::npos);
}

TEST(LoadField, ReadsAGridAndRefusesOneThatIsNot) {
  const fs::path d = fs::temp_directory_path() / ("efish_viewer_field_" + std::to_string(getpid()));
  fs::create_directories(d);
  std::ofstream(d / "field.csv") << "x_m,y_m,phi_V,Ex_V_m,Ey_V_m\n0,0,1,3,4\n1,0,2,0,0\n"
                                    "0,1,nan,nan,nan\n1,1,4,0,1\n";
  const nlohmann::json f = LoadField(d / "field.csv");
  EXPECT_EQ(f.at("nx"), 2);
  EXPECT_EQ(f.at("ny"), 2);
  EXPECT_DOUBLE_EQ(f.at("E_V_m")[0].get<double>(), 5.0);
  EXPECT_TRUE(f.at("phi_V")[2].is_null());  // inside a body
  std::ofstream(d / "bad.csv") << "x_m,y_m,phi_V,Ex_V_m,Ey_V_m\n0,0,1,3,4\n1,0,2,0,0\n"
                                  "0,1,1,1,1\n2,1,4,0,1\n";
  EXPECT_NE(MessageOf([&] { LoadField(d / "bad.csv"); }).find("bad.csv: line 5: not on the grid"),
            std::string::npos);
}

TEST(ViewServer, APortInUseIsNamed) {
  ViewServer first(EFISH_VIEWER_DIR, 0);
  const std::string m = MessageOf([&] { ViewServer second(EFISH_VIEWER_DIR, first.port()); });
  EXPECT_NE(m.find("--port " + std::to_string(first.port()) + ": cannot listen on 127.0.0.1"),
            std::string::npos)
      << m;
  EXPECT_NE(MessageOf([] {
              CheckAssets(fs::temp_directory_path() / "efish_no_such_assets");
            }).find("no index.html"),
            std::string::npos);
}

TEST(ViewServer, ServesTheRunsData) {
  ViewServer server(EFISH_VIEWER_DIR, 0);
  const nlohmann::json run = LoadRun(DefaultRun(), {});
  server.ServeRun(run);
  httplib::Client client("127.0.0.1", server.port());
  auto mode = client.Get("/api/mode");
  ASSERT_TRUE(mode);
  EXPECT_EQ(nlohmann::json::parse(mode->body).at("mode"), "replay");
  auto body = client.Get("/api/run");
  ASSERT_TRUE(body);
  EXPECT_EQ(nlohmann::json::parse(body->body), run);
  auto page = client.Get("/index.html");
  ASSERT_TRUE(page);
  EXPECT_NE(page->body.find("viewer.js"), std::string::npos);
  EXPECT_EQ(client.Get("/api/live")->status, 404);  // not a live run
}

// Reads the live stream's events (name, data) until `end` or `limit` events.
std::vector<std::pair<std::string, nlohmann::json>> ReadEvents(int port, std::size_t limit) {
  std::vector<std::pair<std::string, nlohmann::json>> events;
  std::string buffer;
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(60, 0);
  client.Get("/api/live", [&](const char* data, std::size_t n) {
    buffer.append(data, n);
    for (std::size_t end; (end = buffer.find("\n\n")) != std::string::npos;) {
      const std::string block = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      if (block.rfind("event: ", 0) != 0) continue;  // a comment (idle)
      const std::size_t nl = block.find('\n');
      events.emplace_back(block.substr(7, nl - 7), nlohmann::json::parse(block.substr(nl + 7)));
      if (events.back().first == "end" || events.size() >= limit) return false;
    }
    return true;
  });
  return events;
}

// The default run's scenario and time series (the columns a live stream is made for).
std::pair<scenario::Scenario, CsvData> RunScenarioAndSeries() {
  return {scenario::LoadScenario(DefaultRun() / "scenario.resolved.yaml", {}),
          ParseCsv(ReadTextFile(DefaultRun() / "timeseries.csv"), "timeseries.csv")};
}

// 5000 rows published before the browser connects: the ring holds the last 4096 (the others
// counted as dropped), the one event sends 25 of them evenly spread, the newest among them.
TEST(Frames, TheSceneMadeBeforeTheColumnsDrawsTheSameFrames) {
  // A live run draws its scene before its first tick and binds the series' columns at it.
  const auto [s, csv] = RunScenarioAndSeries();
  const Frames whole(s, csv.columns, "timeseries.csv");
  Frames early(s);
  EXPECT_EQ(early.Header(), whole.Header());
  std::vector<double> row(csv.columns.size(), 0.0);
  for (std::size_t c = 0; c < csv.columns.size(); ++c)
    row[c] = std::strtod(csv.cells[csv.cells.size() / 2][c].c_str(), nullptr);
  EXPECT_THROW(early.Outline(row), std::logic_error);  // no columns yet: not a silent frame
  early.BindColumns(csv.columns, "timeseries.csv");
  EXPECT_EQ(early.Outline(row).outline, whole.Outline(row).outline);
  EXPECT_EQ(early.Traces(row), whole.Traces(row));
  EXPECT_NE(MessageOf([&] { early.BindColumns({"t_s"}, "cut.csv"); }).find("cut.csv: no column"),
            std::string::npos);
}

TEST(ViewServer, StreamsALiveRunAndABrowserThatFallsBehindLosesTheOldestRows) {
  const auto [s, csv] = RunScenarioAndSeries();
  ViewServer server(EFISH_VIEWER_DIR, 0);
  server.StartLive(Frames(s, csv.columns, "timeseries.csv"));
  // 5000 ticks before any browser: the ring keeps the last 4096.
  CsvTable series(csv.columns);
  const int n = 5000;
  std::vector<double> row(csv.columns.size(), 0.0);
  for (int r = 0; r < n; ++r) {
    row[0] = 0.05 * (r + 1);
    row[1] = -0.6 + 1e-4 * r;
    series.AddRow(row);
    server.Publish(series);
  }
  // The browser connects; once its first rows are sent, the run ends.
  std::vector<std::pair<std::string, nlohmann::json>> events;
  std::thread browser([&] { events = ReadEvents(server.port(), 100); });
  for (int i = 0; i < 1200 && server.stats().sent == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  server.EndLive({{"end_reason", "time limit"}});
  browser.join();
  ASSERT_GE(events.size(), 3u);
  EXPECT_EQ(events.front().first, "header");
  EXPECT_EQ(events.front().second.at("name"), s.name);
  std::size_t rows = 0;
  double last_t = 0;
  for (const auto& [name, data] : events) {
    if (name != "frame") continue;
    EXPECT_LE(data.at("rows").size(), 25u);  // at most 25 rows an event, evenly thinned
    rows += data.at("rows").size();
    last_t = data.at("rows").back()[0].get<double>();
    EXPECT_EQ(data.at("outline").size(), 2 * data.at("tags").get<std::string>().size());
  }
  EXPECT_DOUBLE_EQ(last_t, 0.05 * n);  // the newest row is always sent
  EXPECT_EQ(events.back().first, "end");
  EXPECT_EQ(events.back().second.at("end_reason"), "time limit");
  const ViewServer::Stats st = server.stats();
  EXPECT_EQ(st.published, n);
  EXPECT_EQ(st.dropped, n - 4096);  // the ring's bound
  EXPECT_EQ(static_cast<long>(rows) + st.thinned, 4096);
  EXPECT_EQ(st.sent, static_cast<long>(rows));
  // A page that comes (back) after the end is told not to reconnect here: 204.
  httplib::Client late("127.0.0.1", server.port());
  EXPECT_EQ(late.Get("/api/live")->status, 204);
}

TEST(ViewServer, ABrowserThatLeavesMidRunLeavesThePublisherUnharmed) {
  const auto [s, csv] = RunScenarioAndSeries();
  ViewServer server(EFISH_VIEWER_DIR, 0);
  server.StartLive(Frames(s, csv.columns, "timeseries.csv"));
  CsvTable series(csv.columns);
  std::vector<double> row(csv.columns.size(), 0.0);
  auto publish = [&](int count) {
    for (int r = 0; r < count; ++r) {
      row[0] += 0.05;
      series.AddRow(row);
      server.Publish(series);
    }
  };
  publish(10);
  const auto events = ReadEvents(server.port(), 2);  // header, one frame, then the client goes
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].first, "frame");
  publish(100);  // the server finds the stream gone at its next write
  for (int i = 0; i < 400 && server.stats().streams > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(server.stats().streams, 0);
  EXPECT_EQ(server.stats().published, 110);
}

}  // namespace
}  // namespace efish::viewer
