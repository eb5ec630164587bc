// Fuzz targets (label fuzz): the scenario reader, the lab CSV reader and the protocol parser,
// each fed EFISH_FUZZ_INPUTS (1e5 by default) mutated inputs. docs/errors.md has the contract.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "efish/bem3d/gmsh.h"
#include "efish/calibration/fit.h"
#include "efish/calibration/lab_data.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/net/protocol.h"
#include "efish/scenario/scenario.h"
#include "efish/studies/sweep.h"
#include "mutator.h"

namespace {

using efish::InputError;
using efish::fuzz::Mutator;
using efish::fuzz::Shown;

// Feeds `n` inputs to `read`, which returns true when the reader accepted the input (false or a
// `Refusal` exception: refused with the reader's own error). Any other exception fails the
// test, naming the input. Prints the tally; the accepting and the refusing paths must both be
// reached (the mutations are neither all harmless nor all fatal).
template <class Refusal, class Read>
void Feed(const char* target, Mutator& m, Read read, long divisor = 1) {
  const long n = std::max(1000L, efish::fuzz::InputsPerTarget() / divisor);
  long accepted = 0, refused = 0, other = 0;
  for (long i = 0; i < n && other <= 10; ++i) {
    const std::string text = m.Next();
    try {
      read(i, text) ? ++accepted : ++refused;
    } catch (const Refusal&) {
      ++refused;
    } catch (const std::exception& e) {
      ++other;
      ADD_FAILURE() << "input " << i << ": " << typeid(e).name() << ": " << e.what() << "\n"
                    << Shown(text);
    }
  }
  std::printf("%s: %ld inputs, %ld accepted, %ld refused with the reader's error, %ld other\n",
              target, n, accepted, refused, other);
  EXPECT_EQ(other, 0);
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, n / 10);
}

std::vector<std::string> ScenarioCorpus() {
  std::vector<std::string> corpus;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(EFISH_SOURCE_DIR) + "/scenarios")) {
    if (e.path().extension() == ".yaml") corpus.push_back(efish::ReadTextFile(e.path()));
  }
  corpus.push_back("schema_version: 1\n");
  corpus.push_back(
      "schema_version: 1\nobjects:\n  - {shape: polygon, vertices_m: [[0.2, 0.2], [0.4, 0.2], "
      "[0.3, 0.4]]}\n  - {name: A, shape: rectangle, center_m: [-0.3, 0.4], size_m: [0.1, "
      "0.05], angle_deg: 30}\ncontrol:\n  schedule:\n    - {t_s: 0, amplitude_deg: 30}\n");
  return corpus;
}

TEST(Fuzz, ScenarioReader) {
  const std::vector<std::string> corpus = ScenarioCorpus();
  ASSERT_GE(corpus.size(), 5u);
  Mutator m(corpus,
            {": ",
             "\n",
             "  ",
             "- ",
             "[",
             "]",
             "{",
             "}",
             ",",
             "'",
             "\"",
             "1e308",
             "-1e308",
             "nan",
             ".inf",
             "-0",
             "0",
             "1",
             "-1",
             "0.5",
             "1e-300",
             "null",
             "~",
             "true",
             "&a ",
             "*a",
             "!!str ",
             "<<: ",
             "# c",
             "\t",
             "schema_version: 1\n",
             "objects: ",
             "robot: ",
             "electric: ",
             "simulation: ",
             "tank: ",
             "radius_m: ",
             "vertices_m: ",
             "shape: ",
             "polygon",
             "rectangle",
             "circle",
             "model: 3d",
             "joints_deg: ",
             "dt_s: ",
             "element_size_m: ",
             "[0.1, 0.2]",
             "[[0, 0], [1, 0], [0, 1]]"},
            2011);
  Feed<InputError>("scenario reader", m, [](long i, const std::string& text) {
    const efish::scenario::Scenario s = efish::scenario::ParseScenario(text, "fuzz.yaml");
    // An accepted scenario reads back as itself.
    const std::string yaml = efish::scenario::ScenarioToYaml(s);
    if (efish::scenario::ScenarioToYaml(efish::scenario::ParseScenario(yaml, "resolved.yaml")) !=
        yaml) {
      ADD_FAILURE() << "input " << i
                    << ": the resolved scenario does not read back as itself: " << Shown(text);
    }
    return true;
  });
}

TEST(Fuzz, LabCsvReader) {
  const std::string file =
      efish::ReadTextFile(std::string(EFISH_SOURCE_DIR) + "/tests/fuzz/corpus/lab_small.csv");
  const std::string header = file.substr(0, file.find('\n') + 1);
  Mutator m({file, header + "c9,2,1.5,-0.3,0.1,10,5,-5,circle,0.1,0.05,0.03,conducting,e3,-5,5,"
                            "1.5,mA,,0.3,0.15,\n"},
            {",",          "\n",     "\r\n", "\"",          "e1",
             "e6",         "uA",     "mA",   "kA",          "nan",
             "inf",        "-1",     "0",    "1e308",       "1e-320",
             "circle",     "sphere", "none", "insulating",  "conducting",
             "c0",         "c1",     " ",    "current_std", "water_depth_m",
             "object_z_m", "#",      ",,",   "-5",          "5"},
            17);
  Feed<InputError>("lab CSV reader", m, [](long, const std::string& text) {
    efish::calibration::ParseLabData(text, "fuzz.csv");
    return true;
  });
}

TEST(Fuzz, ProtocolParser) {
  using efish::net::Json;
  using efish::net::ProtocolError;
  const std::string env = R"("protocol": "efish", "version": 1, )";
  const std::string body =
      R"({"t_s": 1.25, "nose": [-0.5, 0.01, 0.1], "q_rad": [0.2, -0.1], "alpha_body_rad": -0.05})";
  const std::string currents =
      R"({"t_s": 1.25, "alpha_body_rad": -0.05, "I_A": [1e-5, 2e-5, 1e-5, -2e-5, -2e-5], "elements": 900, "solve_s": 0.02})";
  const std::string gait =
      R"({"amplitude_rad": 0.4, "frequency_hz": 0.8, "wave_number": 0.5, "curvature_rad": 0.1})";
  Mutator m(
      {"{" + env + R"("type": "hello", "seq": 1})",
       "{" + env + R"("type": "solve", "seq": 2, "contour": true, "body": )" + body + "}",
       "{" + env + R"("type": "sense", "seq": 3, "t_s": 1.25, "body": )" + body + R"(, "gait": )" +
           gait + R"(, "currents": )" + currents + "}",
       "{" + env + R"("type": "command", "seq": 3, "t_s": 1.25, "command": )" + gait +
           R"(, "diagnostics": {"I_A": [1, 2, 3, 4, 5], "Ibar_A": [1, 2, 3, 4, null], "c_f": 0.1, "c_h": null}})",
       "{" + env + R"("type": "currents", "seq": 2, "currents": )" + currents + "}"},
      {"\"",
       ",",
       ":",
       "[",
       "]",
       "{",
       "}",
       "null",
       "true",
       "1e999",
       "-1e308",
       "NaN",
       "0",
       "-1",
       "\"seq\": ",
       "\"type\": ",
       "\"version\": 2",
       "\"t_s\": ",
       "\\u0000",
       "\\ud800",
       "[1, 2]",
       "[1, 2, 3]",
       "{}",
       "[]",
       "\"x\""},
      7);
  Feed<ProtocolError>("protocol parser", m, [](long, const std::string& text) {
    efish::net::ReadableSeq(text, 1 << 20);  // never throws
    const Json j = efish::net::ParseMessage(text, 1 << 20);
    // Every field reader a service applies to a message of this kind.
    bool any = false;
    auto field = [&](auto read) {
      try {
        read();
        any = true;
      } catch (const ProtocolError&) {
      }
    };
    field([&] { efish::net::BodyFromJson(efish::net::Object(j, "body", "m"), "m.body"); });
    field([&] { efish::net::ElectricFromJson(efish::net::Object(j, "currents", "m"), "m.c"); });
    field([&] { efish::net::ReportFromJson(j, "m"); });
    field([&] { efish::net::CommandFromJson(efish::net::Object(j, "gait", "m"), "m.gait"); });
    field([&] { efish::net::Number(j, "t_s", "m"); });
    const std::string type = j["type"];
    return any && !type.empty();
  });
}

// The Gmsh MSH 4.1 reader: an octahedron and a two-group file mutated; the reader's InputError
// (naming the file and line, the group or the edge) or a mesh of closed surfaces.
TEST(Fuzz, GmshReader) {
  using efish::bem3d::BoundaryKind;
  using efish::bem3d::ElementBc;
  using efish::bem3d::GroupSpec;
  const std::string octahedron =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 5 \"ball\"\n$EndPhysicalNames\n"
      "$Entities\n0 0 1 0\n1 -1 -1 -1 1 1 1 1 5 0\n$EndEntities\n"
      "$Nodes\n1 6 1 6\n2 1 0 6\n1\n2\n3\n4\n5\n6\n"
      "1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n$EndNodes\n"
      "$Elements\n1 8 1 8\n2 1 2 8\n"
      "1 1 3 5\n2 3 2 5\n3 2 4 5\n4 4 1 5\n5 3 1 6\n6 2 3 6\n7 4 2 6\n8 1 4 6\n$EndElements\n";
  const std::map<std::string, GroupSpec> groups = {
      {"ball", GroupSpec{BoundaryKind::kMixed, ElementBc{efish::bem3d::Bc::kDirichlet, 1.0, 0}, 1.0,
                         false}}};
  Mutator m({octahedron},
            {"\n",
             " ",
             "0",
             "1",
             "2",
             "3",
             "-1",
             "8",
             "9",
             "1e308",
             "nan",
             "inf",
             "-0",
             "$Nodes",
             "$EndNodes",
             "$Elements",
             "$EndElements",
             "$Entities",
             "$PhysicalNames",
             "\"ball\"",
             "\"rock\"",
             "4.1 0 8",
             "2.2 0 8",
             "1 1 3 5\n",
             "\r\n",
             "\t",
             "#"},
            41);
  Feed<InputError>("Gmsh reader", m, [&](long, const std::string& text) {
    efish::bem3d::ParseGmsh(text, "fuzz.msh", groups);
    return true;
  });
}

// The sweep plan: every key of the format mutated against a small base scenario; the plan's
// InputError (file:line: key: rule) or a plan. Each input loads the base scenario, so a tenth
// of the inputs.
// YAML's syntax and the values that stress a reader, for the targets of YAML files, followed by
// a target's own tokens.
std::vector<std::string> WithYamlSyntax(std::vector<std::string> own) {
  std::vector<std::string> t = {": ", "\n",   "  ", "- ",   "[",     "]",   "{",
                                "}",  ",",    "'",  "\"",   "1e308", "nan", "-1",
                                "0",  "null", "~",  "true", "&a ",   "*a",  "#"};
  t.insert(t.end(), own.begin(), own.end());
  return t;
}

TEST(Fuzz, SweepPlanReader) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "efish_fuzz_sweep";
  std::filesystem::create_directories(dir);
  efish::WriteFileAtomic(dir / "base.yaml",
                         "schema_version: 1\ntank: {size_m: [1.4, 0.8]}\nrobot: {start: "
                         "{position_m: [0.0, 0.0]}}\nsimulation: {duration_s: 0.2}\n");
  Mutator m(
      {"sweep_version: 1\nbase: base.yaml\nset: [simulation.duration_s=0.1]\ngrid:\n  "
       "robot.gait.frequency_hz: [0.8, 1.2]\n  robot.start.heading_deg: [0, 10]\n",
       "sweep_version: 1\nbase: base.yaml\nkeep_path: true\nrandom: {samples: 3, seed: 4, "
       "uniform: {robot.start.position_m: [[-0.2, -0.1], [0.2, 0.1]]}}\n"},
      WithYamlSyntax({"100001", "grid", "random", "set", "samples", "seed", "uniform", "base.yaml",
                      "nothere.yaml", "robot.gait.frequency_hz", "objects[0].radius_m",
                      "robot.start", "robot.start.position_m[0]", "="}),
      23);
  Feed<InputError>(
      "sweep plan reader", m,
      [&](long, const std::string& text) {
        const efish::studies::SweepPlan plan = efish::studies::ParseSweep(text, "fuzz.yaml", dir);
        return !plan.points.empty();
      },
      10);
}

// The calibration file: its keys and values mutated; the file's InputError or a configuration.
TEST(Fuzz, CalibrationFileReader) {
  Mutator m({"fit_eta: true\nfit_gains: false\nfit_offsets: true\nfit_contact: false\nloss: "
             "huber\nloss_scale: 2\neta_initial_m: 0.01\neta_min_m: 0.0001\neta_max_m: 1\n"
             "relative_sigma: 0.01\nconductivity_S_m: 0.04\nscene_element_m: 0.02\n"
             "robot_element_m: 0.006\neta_law: one\ncompare_eta_laws: true\n",
             "eta_law: linear_in_depth\n"},
            WithYamlSyntax({"-1e308", ".inf", "1e-300", "false", "yes", "cauchy", "none",
                            "per_electrode", "one", "fit_eta", "eta_max_m"}),
            29);
  Feed<InputError>("calibration file reader", m, [](long, const std::string& text) {
    efish::calibration::CalibrationConfig::Parse(text, "fuzz.yaml");
    return true;
  });
}

}  // namespace
