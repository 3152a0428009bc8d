// Untrusted YAML into the runtime's config overlay: errors are ConfigError, never a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "mimic/core/runtime.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mimic::RuntimeConfig cfg;
  try {
    mimic::config::apply_yaml(cfg, YAML::Load(text));
  } catch (const mimic::config::ConfigError&) {
  } catch (const YAML::Exception&) {
  }
  try {
    mimic::config::apply_yaml(cfg, mimic::config::parse_set(text));
  } catch (const mimic::config::ConfigError&) {
  } catch (const YAML::Exception&) {
  }
  return 0;
}
