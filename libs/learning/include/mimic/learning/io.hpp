#pragma once
// Dataset and model files: protobuf 3 messages (proto/mimic_learning.proto) with a version field.
// Readers give a clear error for a missing file, a file that is not a mimic dataset/model
// (not protobuf, or another message), a wrong version, a truncated file, and inconsistent sizes
// (validate() of dataset.hpp / model.hpp runs on every read and write).
#include <filesystem>
#include <string>
#include <string_view>

#include "mimic/core/expected.hpp"
#include "mimic/learning/dataset.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning {

Expected<std::string> encode_dataset(const Dataset& dataset);
Expected<Dataset> decode_dataset(std::string_view bytes);
Expected<void> save_dataset(const std::filesystem::path& path, const Dataset& dataset);
Expected<Dataset> load_dataset(const std::filesystem::path& path);

Expected<std::string> encode_model(const Model& model);
Expected<Model> decode_model(std::string_view bytes);
Expected<void> save_model(const std::filesystem::path& path, const Model& model);
Expected<Model> load_model(const std::filesystem::path& path);

}  // namespace mimic::learning
