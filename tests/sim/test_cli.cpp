// End-to-end checks of the efish tool's error handling (runs the built binary).
#include <gtest/gtest.h>

#include "efish_cli.h"

namespace {

using efish::testing::CountLines;
using efish::testing::RunEfish;
using efish::testing::WriteTempFile;

TEST(Cli, VersionAndHelp) {
  const efish::testing::CliResult v = RunEfish("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.output.rfind("efish 0.", 0), 0u) << v.output;
  const efish::testing::CliResult h = RunEfish("--help");
  EXPECT_EQ(h.status, 0);
  for (const char* sub : {"run", "currents", "convergence", "validate", "calibrate", "serve"}) {
    EXPECT_NE(h.output.find(sub), std::string::npos) << sub;
  }
}

TEST(Cli, MissingScenarioIsOneClearLine) {
  const efish::testing::CliResult r = RunEfish("run /nonexistent/missing.yaml");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/missing.yaml: cannot open file"), std::string::npos)
      << r.output;
}

TEST(Cli, BadScenarioIsOneClearLine) {
  const auto unknown =
      WriteTempFile("efish_cli_unknown.yaml", "schema_version: 1\nrobot: {colour: red}\n");
  efish::testing::CliResult r = RunEfish("run " + unknown.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("robot.colour: unknown key"), std::string::npos) << r.output;

  const auto type =
      WriteTempFile("efish_cli_type.yaml", "schema_version: 1\nsimulation: {dt_s: fast}\n");
  r = RunEfish("run " + type.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("simulation.dt_s: expected a number in"), std::string::npos) << r.output;
}

TEST(Cli, CheckPrintsResolvedScenario) {
  const auto ok = WriteTempFile("efish_cli_ok.yaml", "schema_version: 1\n");
  const efish::testing::CliResult r =
      RunEfish("run --check " + ok.string() + " --set robot.gait.amplitude_deg=30");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("amplitude_deg: 30"), std::string::npos) << r.output;
}

TEST(Cli, BadFlagIsAnError) {
  const efish::testing::CliResult r = RunEfish("run --no-such-flag x.yaml");
  EXPECT_NE(r.status, 0);
}

}  // namespace
