// The message protocol (docs/protocol.md): parsing, field checks, exact round trips, endpoint
// safety. The services themselves are tested as separate processes in test_services.py.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "efish/core/error.h"
#include "efish/net/protocol.h"

namespace {

using efish::net::Json;
using efish::net::ProtocolError;

std::string CodeOf(const std::string& text, std::size_t max = 1 << 20) {
  try {
    efish::net::ParseMessage(text, max);
  } catch (const ProtocolError& e) {
    return e.code();
  }
  return "ok";
}

TEST(Protocol, ParseRejectsEachKindOfBadMessage) {
  EXPECT_EQ(CodeOf(R"({"protocol":"efish","version":1,"type":"hello"})"), "ok");
  EXPECT_EQ(CodeOf("\x01\x02garbage"), "malformed");
  EXPECT_EQ(CodeOf("[1,2]"), "malformed");
  EXPECT_EQ(CodeOf(R"({"version":1,"type":"hello"})"), "malformed");
  EXPECT_EQ(CodeOf(R"({"protocol":"efish","version":"1","type":"hello"})"), "malformed");
  EXPECT_EQ(CodeOf(R"({"protocol":"efish","version":2,"type":"hello"})"), "version");
  EXPECT_EQ(CodeOf(R"({"protocol":"efish","version":1})"), "malformed");
  EXPECT_EQ(CodeOf(std::string(2048, ' '), 1024), "too_large");
}

// An error reply copies the seq of a message that ParseMessage refuses, when it can be read.
TEST(Protocol, ReadableSeqOfRefusedMessages) {
  EXPECT_EQ(
      efish::net::ReadableSeq(R"({"protocol":"efish","version":2,"type":"hello","seq":9})", 1024),
      9);
  EXPECT_EQ(efish::net::ReadableSeq(R"({"version":1,"seq":"a7"})", 1024), "a7");
  EXPECT_TRUE(efish::net::ReadableSeq(R"({"protocol":"efish","seq":[1]})", 1024).is_null());
  EXPECT_TRUE(efish::net::ReadableSeq(R"({"protocol":"efish","seq":1.5})", 1024).is_null());
  EXPECT_TRUE(efish::net::ReadableSeq("not json", 1024).is_null());
  EXPECT_TRUE(efish::net::ReadableSeq(R"([{"seq":1}])", 1024).is_null());
  EXPECT_TRUE(efish::net::ReadableSeq(R"({"seq":1})" + std::string(2048, ' '), 1024).is_null());
}

TEST(Protocol, SamplesRoundTripExactly) {
  efish::sim::BodySample b{0.35,
                           {efish::Vec2(-0.1234567890123, 1.0 / 3.0), 2.0 / 7.0},
                           {0.1, -0.2},
                           std::nextafter(0.05, 1.0)};
  const efish::sim::BodySample b2 =
      efish::net::BodyFromJson(Json::parse(efish::net::ToJson(b).dump()), "body");
  EXPECT_EQ(b2.t_s, b.t_s);
  EXPECT_EQ(b2.nose.position, b.nose.position);
  EXPECT_EQ(b2.nose.theta, b.nose.theta);
  EXPECT_EQ(b2.q_rad, b.q_rad);
  EXPECT_EQ(b2.alpha_body_rad, b.alpha_body_rad);

  efish::sim::ElectricSample e{
      0.4, 0.01, {1.5e-3, 1.6e-3, 1.5000000000000002e-3, -2.6e-3, -2.6e-3}, 1046, 0.02};
  const efish::sim::ElectricSample e2 =
      efish::net::ElectricFromJson(Json::parse(efish::net::ToJson(e).dump()), "e");
  EXPECT_EQ(e2.I, e.I);
  EXPECT_EQ(e2.elements, 1046);

  efish::sim::ControlReport r;
  r.command = {0.4, 0.8, 0.5, -0.1};
  r.Ic[2] = 1e-3;
  r.c_h = 0.25;
  const efish::sim::ControlReport r2 =
      efish::net::ReportFromJson(Json::parse(efish::net::ToJson(r).dump()), "command");
  EXPECT_EQ(r2.command.curvature_rad, -0.1);
  EXPECT_EQ(r2.Ic, r.Ic);
  EXPECT_EQ(r2.c_h, 0.25);
}

TEST(Protocol, FieldErrorsNameTheField) {
  Json body = efish::net::ToJson(efish::sim::BodySample{});
  body["q_rad"] = {0.1};
  try {
    efish::net::BodyFromJson(body, "solve.body");
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.code(), "bad_field");
    EXPECT_NE(std::string(e.what()).find("solve.body.q_rad"), std::string::npos) << e.what();
  }
  Json cmd = efish::net::ToJson(efish::control::GaitCommand{0.4, -1.0, 0.5, 0.0});
  EXPECT_THROW(efish::net::CommandFromJson(cmd, "command"), ProtocolError);
  cmd["frequency_hz"] = "fast";
  EXPECT_THROW(efish::net::CommandFromJson(cmd, "command"), ProtocolError);
}

TEST(Protocol, MissingDiagnosticsReadAsNaN) {
  Json m = {{"command", efish::net::ToJson(efish::control::GaitCommand{0.4, 0.8, 0.5, 0.1})}};
  const efish::sim::ControlReport r = efish::net::ReportFromJson(m, "command");
  EXPECT_EQ(r.command.frequency_hz, 0.8);
  EXPECT_TRUE(std::isnan(r.Ibar[0]));
  EXPECT_TRUE(std::isnan(r.c_f));
}

TEST(Protocol, ServicesBindLoopbackUnlessAllowed) {
  using efish::net::CheckBindEndpoint;
  EXPECT_NO_THROW(CheckBindEndpoint("tcp://127.0.0.1:5601", false, "k"));
  EXPECT_NO_THROW(CheckBindEndpoint("tcp://localhost:5601", false, "k"));
  EXPECT_THROW(CheckBindEndpoint("tcp://0.0.0.0:5601", false, "k"), efish::InputError);
  EXPECT_THROW(CheckBindEndpoint("tcp://*:5601", false, "k"), efish::InputError);
  EXPECT_NO_THROW(CheckBindEndpoint("tcp://0.0.0.0:5601", true, "k"));
  EXPECT_THROW(CheckBindEndpoint("ipc:///tmp/x", true, "k"), efish::InputError);
  EXPECT_THROW(CheckBindEndpoint("tcp://127.0.0.1:port", false, "k"), efish::InputError);
}

TEST(Protocol, DigestIgnoresTheNetworkSectionOnly) {
  efish::scenario::Scenario a;
  efish::scenario::Scenario b = a;
  b.network.clock = efish::scenario::Clock::kRealtime;
  b.network.electric_endpoint = "tcp://127.0.0.1:6000";
  EXPECT_EQ(efish::scenario::ScenarioDigest(a), efish::scenario::ScenarioDigest(b));
  b.robot.gait.frequency_hz = 0.9;
  EXPECT_NE(efish::scenario::ScenarioDigest(a), efish::scenario::ScenarioDigest(b));
}

}  // namespace
