// The efish message protocol (docs/protocol.md): one JSON object per ZeroMQ frame,
//   {"protocol": "efish", "version": 1, "type": "...", "seq": N, ...}.
// Parsing checks size, JSON, envelope and every field; a bad message is a ProtocolError whose
// code and text go back to the sender as an `error` message.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "efish/sim/parts.h"

namespace efish::net {

inline constexpr int kProtocolVersion = 1;
inline constexpr const char* kProtocolName = "efish";

using Json = nlohmann::json;

/// A message that cannot be served. `code`: malformed, version, unknown_type, bad_field,
/// too_large, state.
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

/// A new message of the given type (envelope filled in).
Json Message(const std::string& type);
/// An error reply; `seq` copied from the request when it had one (null otherwise).
Json ErrorMessage(const std::string& code, const std::string& text, const Json& seq = nullptr);

/// Parses one received frame: at most `max_bytes`, a JSON object, protocol "efish", version 1,
/// a string "type". Throws ProtocolError.
Json ParseMessage(std::string_view bytes, std::size_t max_bytes);
/// The `seq` of a frame that ParseMessage may refuse (another version, no type, ...), so that
/// the error reply can copy it: an integer or a string when the frame is a JSON object of at
/// most `max_bytes` that has one, null otherwise.
Json ReadableSeq(std::string_view bytes, std::size_t max_bytes);

// Field access with clear messages ("solve.body.q_rad: expected an array of 2 finite numbers").
double Number(const Json& j, const char* key, const std::string& where);
const Json& Object(const Json& j, const char* key, const std::string& where);

Json ToJson(const sim::BodySample& b);
sim::BodySample BodyFromJson(const Json& j, const std::string& where);
Json ToJson(const sim::ElectricSample& e);
sim::ElectricSample ElectricFromJson(const Json& j, const std::string& where);
Json ToJson(const control::GaitCommand& c);
control::GaitCommand CommandFromJson(const Json& j, const std::string& where);
/// The command plus its diagnostics (I, Ibar, Ic, c_f, c_h).
Json ToJson(const sim::ControlReport& r);
/// Diagnostics are optional (an external controller may send the command only): missing ones
/// read as NaN.
sim::ControlReport ReportFromJson(const Json& j, const std::string& where);

/// Checks that a service may bind `endpoint`: tcp://HOST:PORT with a loopback host
/// (127.0.0.1, localhost, [::1]) unless `allow_remote`. Throws InputError.
void CheckBindEndpoint(const std::string& endpoint, bool allow_remote, const std::string& key);

}  // namespace efish::net
