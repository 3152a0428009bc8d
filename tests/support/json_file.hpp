#pragma once
// The JSON files `mimic monitor` / `mimic latency` write, read back by the tests.
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace mimic::test {

// The parsed file, or a null json when it is missing or not JSON (the assertions then say so).
inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json();
  try {
    return nlohmann::json::parse(in);
  } catch (...) {
    return nlohmann::json();
  }
}

}  // namespace mimic::test
