#include "efish/net/protocol.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "efish/core/error.h"

namespace efish::net {

Json Message(const std::string& type) {
  return {{"protocol", kProtocolName}, {"version", kProtocolVersion}, {"type", type}};
}

Json ErrorMessage(const std::string& code, const std::string& text, const Json& seq) {
  Json m = Message("error");
  m["code"] = code;
  m["message"] = text;
  m["seq"] = seq;
  return m;
}

Json ParseMessage(std::string_view bytes, std::size_t max_bytes) {
  if (bytes.size() > max_bytes) {
    throw ProtocolError("too_large", "message of " + std::to_string(bytes.size()) +
                                         " bytes exceeds the limit of " +
                                         std::to_string(max_bytes) + " bytes");
  }
  Json j = Json::parse(bytes, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw ProtocolError("malformed", "not a JSON text");
  if (!j.is_object()) throw ProtocolError("malformed", "expected a JSON object");
  const auto p = j.find("protocol");
  if (p == j.end() || !p->is_string() || *p != kProtocolName) {
    throw ProtocolError("malformed", "missing \"protocol\": \"efish\"");
  }
  const auto v = j.find("version");
  if (v == j.end() || !v->is_number_integer()) {
    throw ProtocolError("malformed", "missing integer \"version\"");
  }
  if (v->get<long long>() != kProtocolVersion) {
    throw ProtocolError("version", "protocol version " + v->dump() + " is not supported (this is " +
                                       std::to_string(kProtocolVersion) + ")");
  }
  const auto t = j.find("type");
  if (t == j.end() || !t->is_string()) throw ProtocolError("malformed", "missing string \"type\"");
  return j;
}

Json ReadableSeq(std::string_view bytes, std::size_t max_bytes) {
  if (bytes.size() > max_bytes) return nullptr;
  const Json j = Json::parse(bytes, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return nullptr;  // also a text that is not JSON (discarded)
  const auto seq = j.find("seq");
  if (seq == j.end() || !(seq->is_number_integer() || seq->is_string())) return nullptr;
  return *seq;
}

double Number(const Json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
    throw ProtocolError("bad_field", where + "." + key + ": expected a finite number");
  }
  return it->get<double>();
}

const Json& Object(const Json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_object()) {
    throw ProtocolError("bad_field", where + "." + key + ": expected an object");
  }
  return *it;
}

namespace {

template <std::size_t N>
std::array<double, N> Numbers(const Json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  std::array<double, N> out{};
  bool ok = it != j.end() && it->is_array() && it->size() == N;
  for (std::size_t i = 0; ok && i < N; ++i) {
    ok = (*it)[i].is_number() && std::isfinite((*it)[i].get<double>());
    if (ok) out[i] = (*it)[i].get<double>();
  }
  if (!ok) {
    throw ProtocolError("bad_field", where + "." + key + ": expected an array of " +
                                         std::to_string(N) + " finite numbers");
  }
  return out;
}

// Diagnostics: a missing or null entry reads as NaN.
template <std::size_t N>
std::array<double, N> OptionalNumbers(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) {
    std::array<double, N> nan;
    nan.fill(std::numeric_limits<double>::quiet_NaN());
    return nan;
  }
  return Numbers<N>(j, key, where);
}

double OptionalNumber(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return std::numeric_limits<double>::quiet_NaN();
  return Number(j, key, where);
}

}  // namespace

Json ToJson(const sim::BodySample& b) {
  return {{"t_s", b.t_s},
          {"nose", {b.nose.position.x(), b.nose.position.y(), b.nose.theta}},
          {"q_rad", b.q_rad},
          {"alpha_body_rad", b.alpha_body_rad}};
}

sim::BodySample BodyFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) throw ProtocolError("bad_field", where + ": expected an object");
  sim::BodySample b;
  b.t_s = Number(j, "t_s", where);
  const auto nose = Numbers<3>(j, "nose", where);
  b.nose = {Vec2(nose[0], nose[1]), nose[2]};
  b.q_rad = Numbers<2>(j, "q_rad", where);
  b.alpha_body_rad = Number(j, "alpha_body_rad", where);
  return b;
}

Json ToJson(const sim::ElectricSample& e) {
  return {{"t_s", e.t_s},
          {"alpha_body_rad", e.alpha_body_rad},
          {"I_A", e.I},
          {"elements", e.elements},
          {"solve_s", e.solve_s}};
}

sim::ElectricSample ElectricFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) throw ProtocolError("bad_field", where + ": expected an object");
  sim::ElectricSample e;
  e.t_s = Number(j, "t_s", where);
  e.alpha_body_rad = Number(j, "alpha_body_rad", where);
  e.I = Numbers<control::kElectrodes>(j, "I_A", where);
  e.elements = static_cast<int>(
      OptionalNumber(j, "elements", where) >= 0 ? OptionalNumber(j, "elements", where) : 0);
  const double s = OptionalNumber(j, "solve_s", where);
  e.solve_s = std::isfinite(s) ? s : 0.0;
  return e;
}

Json ToJson(const control::GaitCommand& c) {
  return {{"amplitude_rad", c.amplitude_rad},
          {"frequency_hz", c.frequency_hz},
          {"wave_number", c.wave_number},
          {"curvature_rad", c.curvature_rad}};
}

control::GaitCommand CommandFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) throw ProtocolError("bad_field", where + ": expected an object");
  control::GaitCommand c;
  c.amplitude_rad = Number(j, "amplitude_rad", where);
  c.frequency_hz = Number(j, "frequency_hz", where);
  c.wave_number = Number(j, "wave_number", where);
  c.curvature_rad = Number(j, "curvature_rad", where);
  if (!(c.frequency_hz > 0)) {
    throw ProtocolError("bad_field", where + ".frequency_hz: expected a positive number");
  }
  if (!(c.amplitude_rad >= 0 && c.amplitude_rad <= 1.58) || std::abs(c.curvature_rad) > 1.58) {
    throw ProtocolError("bad_field",
                        where + ": amplitude_rad must be in [0, pi/2], |curvature_rad| <= pi/2");
  }
  return c;
}

Json ToJson(const sim::ControlReport& r) {
  auto array = [](const control::Currents& c) {
    Json a = Json::array();
    for (double x : c) a.push_back(std::isfinite(x) ? Json(x) : Json(nullptr));
    return a;
  };
  return {{"command", ToJson(r.command)},
          {"diagnostics",
           {{"I_A", array(r.I)},
            {"Ibar_A", array(r.Ibar)},
            {"Ic_A", array(r.Ic)},
            {"c_f", r.c_f},
            {"c_h", r.c_h}}}};
}

sim::ControlReport ReportFromJson(const Json& j, const std::string& where) {
  sim::ControlReport r;
  r.command = CommandFromJson(Object(j, "command", where), where + ".command");
  const Json empty = Json::object();
  const Json& d =
      j.contains("diagnostics") && j["diagnostics"].is_object() ? j["diagnostics"] : empty;
  const std::string dw = where + ".diagnostics";
  r.I = OptionalNumbers<control::kElectrodes>(d, "I_A", dw);
  r.Ibar = OptionalNumbers<control::kElectrodes>(d, "Ibar_A", dw);
  r.Ic = OptionalNumbers<control::kElectrodes>(d, "Ic_A", dw);
  r.c_f = OptionalNumber(d, "c_f", dw);
  r.c_h = OptionalNumber(d, "c_h", dw);
  return r;
}

void CheckBindEndpoint(const std::string& endpoint, bool allow_remote, const std::string& key) {
  const std::string prefix = "tcp://";
  const auto colon = endpoint.rfind(':');
  if (endpoint.rfind(prefix, 0) != 0 || colon == std::string::npos || colon < prefix.size()) {
    throw InputError(key + ": expected tcp://HOST:PORT, got '" + endpoint + "'");
  }
  const std::string host = endpoint.substr(prefix.size(), colon - prefix.size());
  const std::string port = endpoint.substr(colon + 1);
  if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError(key + ": the port of '" + endpoint + "' is not a number");
  }
  const bool loopback = host == "127.0.0.1" || host == "localhost" || host == "[::1]";
  if (!loopback && !allow_remote) {
    throw InputError(key + ": binding '" + endpoint +
                     "' would expose the service beyond this machine; use a loopback address "
                     "(127.0.0.1) or set network.allow_remote: true");
  }
}

}  // namespace efish::net
