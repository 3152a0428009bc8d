#include "learned.hpp"

#include "mimic/learning/io.hpp"
#include "mimic/learning/predictor.hpp"

namespace mimic::retargeter {
namespace {
class ModelJoints final : public LearnedJoints {
 public:
  explicit ModelJoints(learning::ModelPredictor p)
      : p_(std::move(p)), out_(p_.joint_count(), 0.0) {}
  std::vector<std::string> joints() const override { return p_.joint_names(); }
  void predict(const std::array<double, kFeatureCount>& features,
               std::vector<double>& out) override {
    p_.predict(std::span<const double>(features.data(), features.size()),
               std::span<double>(out_.data(), out_.size()));
    out.assign(out_.begin(), out_.end());
  }

 private:
  learning::ModelPredictor p_;
  std::vector<double> out_;  // the predictor holds a joint's last value when its inputs are invalid
};
}  // namespace

Expected<std::unique_ptr<LearnedJoints>> load_learned(const std::string& model_file,
                                                      const std::string& robot) {
  auto model = learning::load_model(model_file);
  if (!model) return fail(model.error().message);
  if (model->robot != robot)
    return fail("model " + model_file + " is for robot '" + model->robot + "', not '" + robot +
                "'");
  const auto& names = feature_names();
  std::vector<std::string> features(names.begin(), names.end());
  auto p = learning::ModelPredictor::create(*model, features);
  if (!p) return fail("model " + model_file + ": " + p.error().message);
  return std::unique_ptr<LearnedJoints>(std::make_unique<ModelJoints>(std::move(*p)));
}

}  // namespace mimic::retargeter
