// libFuzzer target (preset fuzz): recordings are external bytes. Any input, read as an MCAP file
// (strict and allow_truncated) and as the CDR payload of every message type (mimic's and the ROS 2
// types), must end in a clean error or a value, never a crash, hang or huge allocation.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "mimic/msg/reflect.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/record/mcap.hpp"

namespace {
template <class... Ts>
void decode_all(mimic::msg::TypeList<Ts...>, const uint8_t* data, size_t size) {
  std::string err;
  (
      [&] {
        Ts msg;
        (void)mimic::record::deserialize_cdr(data, size, msg, err);
      }(),
      ...);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  decode_all(mimic::msg::EveryMessage{}, data, size);
  static const std::string path = "/tmp/fuzz_record_" + std::to_string(getpid()) + ".mcap";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  for (const bool lenient : {false, true}) {
    try {
      mimic::record::McapReader r(path, lenient);
      std::vector<uint8_t> payload;
      for (const auto& m : r.messages()) {
        r.read(m, payload);
        decode_all(mimic::msg::EveryMessage{}, payload.data(), payload.size());
      }
    } catch (const mimic::record::McapError&) {
    }
  }
  return 0;
}
