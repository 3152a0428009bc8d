// Untrusted CDR bytes into every message type's deserialiser: the first byte picks the type.
// fuzz_cdr runs the Cyclone backend's decoder (TypeSupport::deserialize), fuzz_cdr_fast the Fast
// DDS backend's (the registered type's deserialize(), MIMIC_CDR_FUZZ_FAST). libFuzzer hands over a
// heap block of exactly `size` bytes, so an over-read is reported by AddressSanitizer. An accepted
// input must re-encode to a fixpoint: e1 = encode(decoded) decodes, and encode(decode(e1)) == e1.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "mimic/core/type_support_def.hpp"
#include "mimic/msg/reflect.hpp"

namespace {
bool decode(const mimic::dds::TypeSupport& ts, const uint8_t* data, size_t size, void* sample) {
#ifdef MIMIC_CDR_FUZZ_FAST
  return ts.fast_deserialize(data, size, sample);
#else
  return ts.deserialize(data, size, sample);
#endif
}

[[noreturn]] void broken(const char* type, const char* what) {
  std::fprintf(stderr, "%s: %s\n", type, what);
  std::abort();
}

template <class T>
void one(const uint8_t* data, size_t size) {
  const mimic::dds::TypeSupport& ts = mimic::dds::type_support<T>();
  T sample;
  if (!decode(ts, data, size, &sample)) return;
  std::vector<uint8_t> once, twice;
  if (!ts.serialize(&sample, once)) broken(ts.name, "an accepted sample does not encode");
  T back;
  if (!decode(ts, once.data(), once.size(), &back))
    broken(ts.name, "its own encoding does not decode");
  if (!ts.serialize(&back, twice) || once != twice) broken(ts.name, "encode(decode(e1)) != e1");
}
template <class... Ts>
void pick(mimic::msg::TypeList<Ts...>, const uint8_t* data, size_t size) {
  using Fn = void (*)(const uint8_t*, size_t);
  static const Fn fns[] = {&one<Ts>...};
  fns[data[0] % sizeof...(Ts)](data + 1, size - 1);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 0) pick(mimic::msg::EveryMessage{}, data, size);
  return 0;
}
