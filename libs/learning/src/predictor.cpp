#include "mimic/learning/predictor.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::learning {

Expected<WindowedPredictor> WindowedPredictor::create(const JointModel& model,
                                                      std::span<const std::string> feature_names) {
  auto mlp = Mlp::create(model);
  if (!mlp) return tl::unexpected(mlp.error());
  WindowedPredictor p(std::move(*mlp));
  p.joint_ = model.joint;
  p.feature_count_ = feature_names.size();
  for (const auto& in : model.inputs) {
    const auto it = std::find(feature_names.begin(), feature_names.end(), in);
    if (it == feature_names.end())
      return fail("joint model '" + model.joint + "': input '" + in +
                  "' is not among the features provided");
    p.index_.push_back(static_cast<size_t>(it - feature_names.begin()));
  }
  p.n_inputs_ = model.inputs.size();
  p.window_ = model.window;
  p.stride_ = model.stride;
  p.history_ = model.history();
  p.ring_.assign(p.history_ * p.n_inputs_, 0.0);
  p.x_.assign(p.window_ * p.n_inputs_, 0.0);
  return p;
}

std::optional<double> WindowedPredictor::predict(std::span<const double> features) noexcept {
  if (features.size() != feature_count_) return std::nullopt;
  for (const size_t i : index_)
    if (!std::isfinite(features[i])) return std::nullopt;
  head_ = (count_ == 0) ? 0 : (head_ + 1) % history_;
  double* slot = ring_.data() + head_ * n_inputs_;
  for (size_t i = 0; i < n_inputs_; ++i) slot[i] = features[index_[i]];
  if (count_ < history_) ++count_;
  // Lag k is the sample k * stride before the newest; lags older than what was seen repeat the
  // oldest sample seen.
  const size_t oldest_lag = count_ - 1;
  for (size_t k = 0; k < window_; ++k) {
    const size_t lag = std::min(k * stride_, oldest_lag);
    const size_t s = (head_ + history_ - lag) % history_;
    std::copy_n(ring_.data() + s * n_inputs_, n_inputs_, x_.data() + k * n_inputs_);
  }
  return mlp_.predict(x_);
}

void WindowedPredictor::reset() noexcept {
  count_ = 0;
  head_ = 0;
}

Expected<ModelPredictor> ModelPredictor::create(const Model& model,
                                                std::span<const std::string> feature_names) {
  if (auto r = validate(model); !r) return tl::unexpected(r.error());
  ModelPredictor p;
  p.robot_ = model.robot;
  for (const auto& j : model.joints) {
    auto wp = WindowedPredictor::create(j, feature_names);
    if (!wp) return tl::unexpected(wp.error());
    p.joints_.push_back(std::move(*wp));
    p.names_.push_back(j.joint);
  }
  return p;
}

size_t ModelPredictor::predict(std::span<const double> features, std::span<double> out) noexcept {
  if (out.size() != joints_.size()) return 0;
  size_t n = 0;
  for (size_t j = 0; j < joints_.size(); ++j) {
    if (const auto v = joints_[j].predict(features)) {
      out[j] = *v;
      ++n;
    }
  }
  return n;
}

void ModelPredictor::reset() noexcept {
  for (auto& j : joints_) j.reset();
}

}  // namespace mimic::learning
