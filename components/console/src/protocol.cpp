#include "mimic/console/protocol.hpp"

#include <cstring>
#include <nlohmann/json.hpp>

namespace mimic::console {
namespace {

using nlohmann::json;

std::string id_of(const json& j) {
  auto it = j.find("id");
  if (it == j.end() || it->is_null()) return "";
  if (!(it->is_string() || it->is_number_integer() || it->is_number_unsigned())) return "";
  std::string s = it->dump();
  return s.size() <= 80 ? s : "";
}

void put_le(std::string& s, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// Valid UTF-8 without control characters other than tab / newline (the robot speaks it).
bool speakable(const std::string& s) {
  try {
    (void)json(s).dump();  // throws on invalid UTF-8
  } catch (const json::exception&) {
    return false;
  }
  for (unsigned char c : s)
    if (c < 0x20 && c != '\t' && c != '\n') return false;
  return true;
}

}  // namespace

const char* to_string(Op op) {
  switch (op) {
    case Op::estop: return "estop";
    case Op::reset: return "reset";
    case Op::enable: return "enable";
    case Op::say: return "say";
    case Op::mode: return "mode";
    case Op::posture: return "posture";
    case Op::record: return "record";
    case Op::calibrate: return "calibrate";
    case Op::plot: return "plot";
  }
  return "?";
}

std::variant<Request, RequestError> parse_request(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return RequestError{"", "not JSON"};
  if (!j.is_object()) return RequestError{"", "a request is a JSON object"};
  Request r;
  r.id = id_of(j);
  auto fail = [&](std::string m) { return RequestError{r.id, std::move(m)}; };
  auto op = j.find("op");
  if (op == j.end() || !op->is_string()) return fail("missing \"op\"");
  const std::string name = op->get<std::string>();
  auto boolean = [&](const char* key, bool& out, bool required) -> std::optional<RequestError> {
    auto it = j.find(key);
    if (it == j.end()) {
      if (required) return fail(std::string("missing \"") + key + "\"");
      return std::nullopt;
    }
    if (!it->is_boolean()) return fail(std::string("\"") + key + "\" must be true or false");
    out = it->get<bool>();
    return std::nullopt;
  };
  auto string = [&](const char* key, std::string& out, size_t max,
                    bool required) -> std::optional<RequestError> {
    auto it = j.find(key);
    if (it == j.end()) {
      if (required) return fail(std::string("missing \"") + key + "\"");
      return std::nullopt;
    }
    if (!it->is_string()) return fail(std::string("\"") + key + "\" must be a string");
    out = it->get<std::string>();
    if (out.size() > max)
      return fail(std::string("\"") + key + "\" longer than " + std::to_string(max) + " bytes");
    return std::nullopt;
  };
  std::optional<RequestError> e;
  if (name == "estop") {
    r.op = Op::estop;
  } else if (name == "reset" || name == "enable") {
    r.op = name == "reset" ? Op::reset : Op::enable;
    if ((e = boolean("confirm", r.confirm, true))) return *e;
    auto it = j.find("view_seq");
    if (it == j.end()) return fail("missing \"view_seq\" (the seq of the newest state shown)");
    if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<int64_t>() >= 0))
      return fail("\"view_seq\" must be a non-negative integer");
    r.view_seq = it->get<uint64_t>();
  } else if (name == "say") {
    r.op = Op::say;
    if ((e = string("text", r.text, kMaxSpeechChars, true))) return *e;
    if ((e = string("language", r.language, 32, false))) return *e;
    if (r.text.empty()) return fail("\"text\" is empty");
    if (!speakable(r.text)) return fail("\"text\" is not valid UTF-8 text");
    for (char c : r.language)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'))
        return fail("\"language\" must be an espeak-ng voice name (letters, digits, - and _)");
  } else if (name == "mode") {
    r.op = Op::mode;
    if ((e = string("mode", r.mode, 32, true))) return *e;
    if (r.mode != "idle" && r.mode != "gamepad" && r.mode != "full_body")
      return fail("\"mode\" must be idle, gamepad or full_body");
  } else if (name == "posture") {
    r.op = Op::posture;
    if ((e = string("posture", r.posture, 64, true))) return *e;
    if (r.posture.empty()) return fail("\"posture\" is empty");
  } else if (name == "record" || name == "calibrate") {
    r.op = name == "record" ? Op::record : Op::calibrate;
    if ((e = boolean("start", r.start, true))) return *e;
  } else if (name == "plot") {
    r.op = Op::plot;
    auto it = j.find("joints");
    if (it == j.end() || !it->is_array()) return fail("\"joints\" must be an array of joint names");
    if (it->size() > kMaxPlotJoints)
      return fail("at most " + std::to_string(kMaxPlotJoints) + " joints are plotted");
    for (const auto& x : *it) {
      if (!x.is_string() || x.get<std::string>().size() > 64)
        return fail("\"joints\" must be joint names");
      r.joints.push_back(x.get<std::string>());
    }
  } else {
    return fail("unknown op '" + name.substr(0, 40) + "'");
  }
  return r;
}

std::string result_json(const std::string& id, bool ok, const std::string& error) {
  json j{{"op", "result"}, {"ok", ok}};
  j["id"] = id.empty() ? json(nullptr) : json::parse(id, nullptr, false);
  if (!error.empty()) j["error"] = error;
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string video_frame(VideoChannel ch, int64_t source_stamp_ns, const uint8_t* jpeg, size_t n) {
  std::string s;
  s.reserve(9 + n);
  s.push_back(static_cast<char>(ch));
  put_le(s, static_cast<uint64_t>(source_stamp_ns), 8);
  s.append(reinterpret_cast<const char*>(jpeg), n);
  return s;
}

std::string foxglove_server_info(const std::string& name, const std::string& session_id) {
  json j{{"op", "serverInfo"},
         {"name", name},
         {"capabilities", json::array()},
         {"supportedEncodings", json::array()},
         {"metadata", json::object()},
         {"sessionId", session_id}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string foxglove_advertise(const std::vector<const Channel*>& channels) {
  json list = json::array();
  for (const Channel* c : channels) {
    list.push_back({{"id", c->id},
                    {"topic", c->topic},
                    {"encoding", c->encoding},
                    {"schemaName", c->schema_name},
                    {"schema", c->schema ? *c->schema : std::string()},
                    {"schemaEncoding", c->schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump(-1, ' ', false,
                                                            json::error_handler_t::replace);
}

std::string foxglove_unadvertise(const std::vector<uint32_t>& ids) {
  return json{{"op", "unadvertise"}, {"channelIds", ids}}.dump(-1, ' ', false,
                                                               json::error_handler_t::replace);
}

std::string foxglove_status(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string foxglove_message(uint32_t subscription, uint64_t receive_ns, const uint8_t* payload,
                             size_t n) {
  std::string s;
  s.reserve(13 + n);
  s.push_back(0x01);
  put_le(s, subscription, 4);
  put_le(s, receive_ns, 8);
  s.append(reinterpret_cast<const char*>(payload), n);
  return s;
}

std::variant<Subscribe, Unsubscribe, std::string> parse_foxglove(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::string("not a JSON object");
  auto op = j.find("op");
  if (op == j.end() || !op->is_string()) return std::string("missing \"op\"");
  auto u32 = [](const json& x) -> std::optional<uint32_t> {
    if (!x.is_number_unsigned() && !(x.is_number_integer() && x.get<int64_t>() >= 0))
      return std::nullopt;
    const uint64_t v = x.get<uint64_t>();
    if (v > UINT32_MAX) return std::nullopt;
    return static_cast<uint32_t>(v);
  };
  const std::string name = op->get<std::string>();
  if (name == "subscribe") {
    auto it = j.find("subscriptions");
    if (it == j.end() || !it->is_array()) return std::string("subscribe: no \"subscriptions\"");
    Subscribe s;
    for (const auto& x : *it) {
      if (!x.is_object() || !x.contains("id") || !x.contains("channelId"))
        return std::string("subscribe: each subscription needs \"id\" and \"channelId\"");
      auto id = u32(x["id"]), ch = u32(x["channelId"]);
      if (!id || !ch) return std::string("subscribe: ids must be uint32");
      s.subscriptions.emplace_back(*id, *ch);
    }
    return s;
  }
  if (name == "unsubscribe") {
    auto it = j.find("subscriptionIds");
    if (it == j.end() || !it->is_array()) return std::string("unsubscribe: no \"subscriptionIds\"");
    Unsubscribe u;
    for (const auto& x : *it) {
      auto id = u32(x);
      if (!id) return std::string("unsubscribe: ids must be uint32");
      u.ids.push_back(*id);
    }
    return u;
  }
  return "unsupported op '" + name.substr(0, 40) + "' (capabilities: none)";
}

}  // namespace mimic::console
