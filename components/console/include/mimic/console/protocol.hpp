#pragma once
// The two WebSocket protocols the console speaks (docs/console.md), as pure functions:
//   mimic.console.v1       the page's: JSON requests in, JSON state / replies and JPEG frames out
//   foxglove.websocket.v1  Foxglove's: serverInfo / advertise / status out, subscribe /
//                          unsubscribe in, binary message frames (opcode 1) out
// Parsing never throws: malformed text, wrong types, unknown ops and out-of-range values come
// back as an error message for the client.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::console {

inline constexpr const char* kConsoleSubprotocol = "mimic.console.v1";
inline constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

// ---- mimic.console.v1 -------------------------------------------------------------------------

enum class Op { estop, reset, enable, say, mode, posture, record, calibrate, plot };
const char* to_string(Op op);

struct Request {
  Op op = Op::estop;
  std::string id;  // the request's "id" as JSON text ("" = none), echoed in the result
  bool confirm = false;
  std::optional<uint64_t> view_seq;
  bool start = false;
  std::string text, language;       // say
  std::string mode;                 // idle | gamepad | full_body
  std::string posture;              // posture
  std::vector<std::string> joints;  // plot
};

struct RequestError {
  std::string id;  // "" when the id could not be read
  std::string message;
};

inline constexpr size_t kMaxSpeechChars = 500;
inline constexpr size_t kMaxPlotJoints = 6;

// One text frame from a page. Checks shapes and types only; whether a joint exists or a view is
// fresh is the node's to decide.
std::variant<Request, RequestError> parse_request(const std::string& text);

// {"op":"result","id":<id>,"ok":...,"error":...}
std::string result_json(const std::string& id, bool ok, const std::string& error = "");

// Binary video frame of the page: channel byte, int64 LE source stamp, JPEG.
enum class VideoChannel : uint8_t { camera = 1, stereo = 2 };
std::string video_frame(VideoChannel ch, int64_t source_stamp_ns, const uint8_t* jpeg, size_t n);

// ---- foxglove.websocket.v1 --------------------------------------------------------------------

struct Channel {
  uint32_t id = 0;
  std::string topic;            // as clients see it (the DDS topic name)
  std::string encoding;         // "cdr"
  std::string schema_name;      // mimic::msg::JointState, sensor_msgs/msg/JointState
  std::string schema_encoding;  // omgidl | ros2msg
  const std::string* schema = nullptr;
};

std::string foxglove_server_info(const std::string& name, const std::string& session_id);
std::string foxglove_advertise(const std::vector<const Channel*>& channels);
std::string foxglove_unadvertise(const std::vector<uint32_t>& ids);
// level 0 info, 1 warning, 2 error
std::string foxglove_status(int level, const std::string& message);
// opcode 0x01 | uint32 LE subscription id | uint64 LE receive time (ns) | payload
std::string foxglove_message(uint32_t subscription, uint64_t receive_ns, const uint8_t* payload,
                             size_t n);

struct Subscribe {
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;  // (subscription id, channel id)
};
struct Unsubscribe {
  std::vector<uint32_t> ids;
};
// Text frames from a Foxglove client; anything else (other ops of the protocol this server does
// not advertise as capabilities, malformed JSON) is an error text for a status message.
std::variant<Subscribe, Unsubscribe, std::string> parse_foxglove(const std::string& text);

}  // namespace mimic::console
