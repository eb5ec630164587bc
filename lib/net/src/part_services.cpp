// The electric and the sensorimotor services: a part of the simulator behind a request loop.
// Each binds first and builds its part on a worker thread (Preparation): `hello` says whether
// it is ready, and requests that need the part wait for it with a `not_ready` error.
#include <optional>

#include "efish/core/error.h"
#include "efish/model/robot_geometry.h"
#include "efish/net/protocol.h"
#include "efish/net/services.h"
#include "efish/scenario/mapping.h"
#include "server.h"

namespace efish::net {

namespace {

Json Hello(const std::string& service, const scenario::Scenario& s, bool ready) {
  Json m = Message("hello");
  m["service"] = service;
  m["scenario"] = s.name;
  m["scenario_digest"] = scenario::ScenarioDigest(s);
  m["ready"] = ready;
  return m;
}

[[noreturn]] void UnknownType(const std::string& service, const std::string& type) {
  throw ProtocolError("unknown_type", "the " + service + " service does not serve '" + type + "'");
}

}  // namespace

int ServeElectric(const scenario::Scenario& s) {
  Server server("electric", s.network.electric_endpoint, "network.electric_endpoint", s.network);
  Preparation<sim::ElectricPart> prepared([&s] {
    auto part = std::make_unique<sim::ElectricPart>(s);
    // A warm-up solve at the start pose (the first solve allocates and touches the blocks), so
    // that a real-time run does not miss its first deadline.
    part->Solve({0.0,
                 {s.robot.start.position_m, DegToRad(s.robot.start.heading_deg)},
                 {DegToRad(s.robot.joints_deg[0]), DegToRad(s.robot.joints_deg[1])},
                 0.0});
    return part;
  });
  const model::RobotGeometry geometry = scenario::RobotGeometryOf(s);
  auto ready = [&] { return prepared.Ready(); };
  return server.Run(
      [&](const Json& req) -> Json {
        const std::string type = req["type"];
        if (type == "hello") return Hello("electric", s, ready());
        if (type == "reset") return Message("ok");  // the electric part keeps no run state
        if (type != "solve") UnknownType("electric", type);
        const sim::BodySample body = BodyFromJson(Object(req, "body", "solve"), "solve.body");
        // The bodies `efish currents` refuses: joint angles the outline is not tested for, a
        // body across the tank's wall or an object.
        if (const std::string why = model::JointRangeProblem(body.q_rad); !why.empty())
          throw ProtocolError("bad_field", "solve.body.q_rad: " + why);
        if (const std::string why = scenario::BodyPlacementProblem(s, body.nose, body.q_rad);
            !why.empty())
          throw ProtocolError("bad_field", "solve.body: the robot's body " + why);
        Json reply = Message("currents");
        reply["currents"] = ToJson(prepared.get().Solve(body));
        const auto contour = req.find("contour");
        if (contour != req.end() && !contour->is_boolean())
          throw ProtocolError("bad_field", "solve.contour: expected true or false");
        if (contour != req.end() && contour->get<bool>()) {
          Json c = Json::array();
          for (const Vec2& p : model::RobotOutline(geometry, body.nose, body.q_rad).vertices)
            c.push_back({p.x(), p.y()});
          reply["contour_m"] = c;
        }
        return reply;
      },
      ready);
}

int ServeControl(const scenario::Scenario& s, const std::string& free_space_out) {
  Server server("control", s.network.control_endpoint, "network.control_endpoint", s.network);
  Preparation<sim::ControlPart> prepared(
      [&s, free_space_out] { return std::make_unique<sim::ControlPart>(s, free_space_out); });
  auto ready = [&] { return prepared.Ready(); };
  double last_t = -1.0;
  return server.Run(
      [&](const Json& req) -> Json {
        const std::string type = req["type"];
        if (type == "hello") return Hello("control", s, ready());
        sim::ControlPart& part = prepared.get();
        if (type == "reset") {
          part.Reset();
          last_t = -1.0;
          return Message("ok");
        }
        if (type != "sense") UnknownType("control", type);
        const double t = Number(req, "t_s", "sense");
        std::optional<sim::ElectricSample> e;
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
      },
      ready);
}

}  // namespace efish::net
