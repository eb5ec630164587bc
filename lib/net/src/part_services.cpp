// The electric and the sensorimotor services: a part of the simulator behind a request loop.
#include <optional>

#include "efish/core/error.h"
#include "efish/model/robot_geometry.h"
#include "efish/net/protocol.h"
#include "efish/net/services.h"
#include "efish/sim/mapping.h"
#include "server.h"

namespace efish::net {

namespace {

Json Hello(const std::string& service, const Scenario& s) {
  Json m = Message("hello");
  m["service"] = service;
  m["scenario"] = s.name;
  m["scenario_digest"] = ScenarioDigest(s);
  return m;
}

[[noreturn]] void UnknownType(const std::string& service, const std::string& type) {
  throw ProtocolError("unknown_type", "the " + service + " service does not serve '" + type + "'");
}

}  // namespace

int ServeElectric(const Scenario& s) {
  ElectricPart part(s);
  const RobotGeometry geometry = RobotGeometryOf(s);
  // A warm-up solve at the start pose (the first solve allocates and touches the blocks), so
  // that a real-time run does not miss its first deadline.
  part.Solve({0.0,
              {s.robot.start.position_m, DegToRad(s.robot.start.heading_deg)},
              {DegToRad(s.robot.joints_deg[0]), DegToRad(s.robot.joints_deg[1])},
              0.0});
  Server server("electric", s.network.electric_endpoint, "network.electric_endpoint", s.network);
  return server.Run([&](const Json& req) -> Json {
    const std::string type = req["type"];
    if (type == "hello") return Hello("electric", s);
    if (type == "reset") return Message("ok");  // the electric part keeps no run state
    if (type != "solve") UnknownType("electric", type);
    const BodySample body = BodyFromJson(Object(req, "body", "solve"), "solve.body");
    Json reply = Message("currents");
    reply["currents"] = ToJson(part.Solve(body));
    if (req.value("contour", false)) {
      Json c = Json::array();
      for (const Vec2& p : RobotOutline(geometry, body.nose, body.q_rad).vertices)
        c.push_back({p.x(), p.y()});
      reply["contour_m"] = c;
    }
    return reply;
  });
}

int ServeControl(const Scenario& s, const std::string& free_space_out) {
  ControlPart part(s, free_space_out);
  Server server("control", s.network.control_endpoint, "network.control_endpoint", s.network);
  double last_t = -1.0;
  return server.Run([&](const Json& req) -> Json {
    const std::string type = req["type"];
    if (type == "hello") return Hello("control", s);
    if (type == "reset") {
      part.Reset();
      last_t = -1.0;
      return Message("ok");
    }
    if (type != "sense") UnknownType("control", type);
    const double t = Number(req, "t_s", "sense");
    std::optional<ElectricSample> e;
    if (req.contains("currents") && !req["currents"].is_null())
      e = ElectricFromJson(req["currents"], "sense.currents");
    if (e && !(e->t_s > last_t)) {
      throw ProtocolError("state", "sense.currents.t_s = " + std::to_string(e->t_s) +
                                       " is not after the previous solve (" +
                                       std::to_string(last_t) + "); send reset to start over");
    }
    if (e) last_t = e->t_s;
    Json reply = Message("command");
    reply.update(ToJson(part.Update(t, e ? &*e : nullptr)));
    reply["t_s"] = t;
    return reply;
  });
}

}  // namespace efish::net
