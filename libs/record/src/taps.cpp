#include "mimic/record/taps.hpp"

#include "mimic/msg/all.hpp"
#include "mimic/msg/ros2_definitions.hpp"
#include "mimic/record/cdr.hpp"

namespace mimic::record {
namespace {

template <class T>
class TypedTap : public Tap {
 public:
  TypedTap(dds::Participant& p, const std::string& topic, const dds::Qos& qos,
           std::function<void()> on_data)
      : reader_(p.reader<T>(topic, qos)) {
    reader_->on_data(std::move(on_data));
  }
  size_t drain(const Sink& sink) override {
    size_t n = 0;
    while (reader_->take_next(sample_)) {
      serialize_cdr(sample_, buffer_);
      int64_t publish_ns = 0;
      if constexpr (dds::detail::HasHeader<T>::value)
        publish_ns = sample_.header().publish_stamp_ns();
      sink(buffer_, publish_ns);
      ++n;
    }
    return n;
  }
  uint64_t gaps() const override { return reader_->gaps(); }
  uint64_t out_of_order() const override { return reader_->out_of_order(); }
  uint64_t malformed() const override { return reader_->malformed(); }
  size_t matched() const override { return reader_->matched_writers(); }

 private:
  std::unique_ptr<dds::Reader<T>> reader_;
  T sample_;
  std::vector<uint8_t> buffer_;
};

template <class T>
std::unique_ptr<Tap> make_tap(dds::Participant& p, const std::string& topic, const dds::Qos& qos,
                              std::function<void()> on_data) {
  return std::make_unique<TypedTap<T>>(p, topic, qos, std::move(on_data));
}

template <class... Ts>
void add_mimic_types(std::map<std::string, TapType>& table, msg::TypeList<Ts...>) {
  (table.emplace(msg::TypeName<Ts>::value, TapType{&make_tap<Ts>, msg::TypeName<Ts>::value,
                                                   "omgidl", &idl_schema_text(), false}),
   ...);
}

template <class T>
const std::string* ros2_text() {
  static const std::string text = msg::Ros2Definition<T>::text;
  return &text;
}

template <class... Ts>
void add_ros2_types(std::map<std::string, TapType>& table, msg::TypeList<Ts...>) {
  (table.emplace(msg::TypeName<Ts>::value, TapType{&make_tap<Ts>, msg::Ros2Definition<Ts>::name,
                                                   "ros2msg", ros2_text<Ts>(), true}),
   ...);
}

}  // namespace

const std::map<std::string, TapType>& tap_types() {
  static const auto table = [] {
    std::map<std::string, TapType> t;
    add_mimic_types(t, msg::AllMessages{});
    add_ros2_types(t, msg::Ros2Messages{});
    return t;
  }();
  return table;
}

}  // namespace mimic::record
