// libFuzzer target (preset fuzz): dataset / model files are external bytes. Whatever decodes
// must also run: a decoded model builds predictors and predicts without crashing.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "mimic/learning/io.hpp"
#include "mimic/learning/predictor.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (auto d = mimic::learning::decode_dataset(bytes)) (void)mimic::learning::split(*d, {{}, 0.2});
  if (auto m = mimic::learning::decode_model(bytes)) {
    std::vector<std::string> names;
    for (const auto& j : m->joints)
      for (const auto& in : j.inputs) names.push_back(in);
    if (auto p = mimic::learning::ModelPredictor::create(*m, names)) {
      std::vector<double> f(names.size(), 0.5), out(p->joint_count());
      for (int i = 0; i < 3; ++i) p->predict(f, out);
    }
  }
  return 0;
}
