// Untrusted CDR bytes into every message type's deserialiser: the first byte picks the type.
#include <cstddef>
#include <cstdint>

#include "mimic/core/type_support_def.hpp"
#include "mimic/msg/reflect.hpp"

namespace {
template <class T>
void one(const uint8_t* data, size_t size) {
  T sample;
  mimic::dds::type_support<T>().deserialize(data, size, &sample);
}
template <class... Ts>
void pick(mimic::msg::TypeList<Ts...>, const uint8_t* data, size_t size) {
  using Fn = void (*)(const uint8_t*, size_t);
  static const Fn fns[] = {&one<Ts>...};
  fns[data[0] % sizeof...(Ts)](data + 1, size - 1);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 0) pick(mimic::msg::AllMessages{}, data, size);
  return 0;
}
