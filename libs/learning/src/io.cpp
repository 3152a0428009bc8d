#include "mimic/learning/io.hpp"

#include <google/protobuf/stubs/logging.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>
#include <type_traits>

#include "mimic_learning.pb.h"

namespace mimic::learning {
namespace {

template <class V, class R>
void assign(R* field, const V& v) {
  field->Clear();
  field->Reserve(static_cast<int>(v.size()));
  for (const auto& x : v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::string>)
      *field->Add() = x;
    else
      field->Add(x);
  }
}

template <class R>
std::vector<std::string> strings(const R& r) {
  return {r.begin(), r.end()};
}

template <class R>
std::vector<double> doubles(const R& r) {
  return {r.begin(), r.end()};
}

// ---- dataset ------------------------------------------------------------------------------

pb::Dataset to_pb(const Dataset& d) {
  pb::Dataset m;
  m.set_version(d.version);
  m.set_robot(d.robot);
  assign(m.mutable_feature_names(), d.feature_names);
  assign(m.mutable_joint_names(), d.joint_names);
  for (const auto& r : d.ranges) {
    auto* pr = m.add_ranges();
    pr->set_lower(r.lower);
    pr->set_upper(r.upper);
  }
  m.set_rate_hz(d.rate_hz);
  for (const auto& mo : d.motions) {
    auto* pm = m.add_motions();
    pm->set_name(mo.name);
    pm->set_repetition(mo.repetition);
    pm->mutable_samples()->Reserve(static_cast<int>(mo.samples.size()));
    for (const auto& s : mo.samples) {
      auto* ps = pm->add_samples();
      ps->set_stamp_ns(s.stamp_ns);
      assign(ps->mutable_features(), s.features);
      assign(ps->mutable_joints(), s.joints);
    }
  }
  for (const auto& ji : d.joint_inputs) {
    auto* p = m.add_joint_inputs();
    p->set_joint(ji.joint);
    assign(p->mutable_inputs(), ji.inputs);
  }
  m.set_sample_count(d.sample_count());
  return m;
}

Dataset from_pb(const pb::Dataset& m) {
  Dataset d;
  d.version = m.version();
  d.robot = m.robot();
  d.feature_names = strings(m.feature_names());
  d.joint_names = strings(m.joint_names());
  for (const auto& r : m.ranges()) d.ranges.push_back({r.lower(), r.upper()});
  d.rate_hz = m.rate_hz();
  d.motions.reserve(static_cast<size_t>(m.motions_size()));
  for (const auto& pm : m.motions()) {
    Motion mo{pm.name(), pm.repetition(), {}};
    mo.samples.reserve(static_cast<size_t>(pm.samples_size()));
    for (const auto& ps : pm.samples())
      mo.samples.push_back({ps.stamp_ns(), doubles(ps.features()), doubles(ps.joints())});
    d.motions.push_back(std::move(mo));
  }
  for (const auto& p : m.joint_inputs()) d.joint_inputs.push_back({p.joint(), strings(p.inputs())});
  return d;
}

// ---- model --------------------------------------------------------------------------------

pb::Model to_pb(const Model& model) {
  pb::Model m;
  m.set_version(model.version);
  m.set_robot(model.robot);
  for (const auto& j : model.joints) {
    auto* p = m.add_joints();
    p->set_joint(j.joint);
    assign(p->mutable_inputs(), j.inputs);
    p->set_window(j.window);
    p->set_stride(j.stride);
    auto* n = p->mutable_normalisation();
    assign(n->mutable_input_mean(), j.normalisation.input_mean);
    assign(n->mutable_input_scale(), j.normalisation.input_scale);
    n->set_output_lower(j.normalisation.output_lower);
    n->set_output_upper(j.normalisation.output_upper);
    p->set_hidden(j.hidden);
    p->set_activation(j.activation);
    assign(p->mutable_weights(), j.weights);
    p->set_trainer(j.trainer);
    auto* r = p->mutable_report();
    r->set_train_error_pct(j.report.train_error_pct);
    if (j.report.heldout_error_pct) r->set_heldout_error_pct(*j.report.heldout_error_pct);
    r->set_seconds(j.report.seconds);
    r->set_evaluations(j.report.evaluations);
    p->set_seed(j.seed);
  }
  m.set_joint_count(static_cast<uint32_t>(model.joints.size()));
  return m;
}

Model from_pb(const pb::Model& m) {
  Model model;
  model.version = m.version();
  model.robot = m.robot();
  for (const auto& p : m.joints()) {
    JointModel j;
    j.joint = p.joint();
    j.inputs = strings(p.inputs());
    j.window = p.window();
    j.stride = p.stride();
    j.normalisation.input_mean = doubles(p.normalisation().input_mean());
    j.normalisation.input_scale = doubles(p.normalisation().input_scale());
    j.normalisation.output_lower = p.normalisation().output_lower();
    j.normalisation.output_upper = p.normalisation().output_upper();
    j.hidden = p.hidden();
    j.activation = p.activation();
    j.weights = doubles(p.weights());
    j.trainer = p.trainer();
    j.report.train_error_pct = p.report().train_error_pct();
    if (p.report().has_heldout_error_pct())
      j.report.heldout_error_pct = p.report().heldout_error_pct();
    j.report.seconds = p.report().seconds();
    j.report.evaluations = p.report().evaluations();
    j.seed = p.seed();
    model.joints.push_back(std::move(j));
  }
  return model;
}

// ---- bytes / files ------------------------------------------------------------------------

template <class Msg>
Expected<Msg> parse(std::string_view bytes, const char* kind) {
  if (bytes.empty()) return fail(std::string("empty: not a mimic ") + kind + " file");
  Msg m;
  bool ok = false;
  {
    google::protobuf::LogSilencer quiet;  // the error below says what is wrong
    ok = m.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()));
  }
  if (bytes.size() > static_cast<size_t>(INT32_MAX)) ok = false;
  if (!ok)
    return fail(std::string("not a valid mimic ") + kind +
                " file (truncated, corrupt or not protobuf)");
  if (!m.GetReflection()->GetUnknownFields(m).empty())
    return fail(std::string("not a mimic ") + kind + " file (it has fields a " + kind +
                " does not: another file type?)");
  if (m.version() == 0)
    return fail(std::string("not a mimic ") + kind + " file (no version field)");
  return m;
}

Expected<std::string> read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return fail("'" + path.string() + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open '" + path.string() + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return fail("cannot read '" + path.string() + "'");
  return ss.str();
}

Expected<void> write_file(const std::filesystem::path& path, const std::string& bytes) {
  // Write a sibling temporary file and rename it: a reader never sees half a file.
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return fail("cannot write '" + path.string() + "': " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return fail("cannot write '" + path.string() + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return fail("cannot write '" + path.string() + "': rename failed");
  }
  return {};
}

}  // namespace

Expected<std::string> encode_dataset(const Dataset& d) {
  if (auto r = validate(d); !r) return fail("invalid dataset: " + r.error().message);
  return to_pb(d).SerializeAsString();
}

Expected<Dataset> decode_dataset(std::string_view bytes) {
  auto m = parse<pb::Dataset>(bytes, "dataset");
  if (!m) return tl::unexpected(m.error());
  if (m->version() != kDatasetVersion)
    return fail("dataset version " + std::to_string(m->version()) + ", this build reads version " +
                std::to_string(kDatasetVersion));
  // sample_count is the last field written: a file cut anywhere before it reads 0 here.
  uint64_t n = 0;
  for (const auto& mo : m->motions()) n += static_cast<uint64_t>(mo.samples_size());
  if (m->sample_count() != n)
    return fail("truncated dataset: it holds " + std::to_string(n) + " samples, its count says " +
                std::to_string(m->sample_count()));
  Dataset d = from_pb(*m);
  if (auto r = validate(d); !r) return fail("invalid dataset: " + r.error().message);
  return d;
}

Expected<void> save_dataset(const std::filesystem::path& path, const Dataset& d) {
  auto bytes = encode_dataset(d);
  if (!bytes) return fail("'" + path.string() + "': " + bytes.error().message);
  return write_file(path, *bytes);
}

Expected<Dataset> load_dataset(const std::filesystem::path& path) {
  auto bytes = read_file(path);
  if (!bytes) return tl::unexpected(bytes.error());
  auto d = decode_dataset(*bytes);
  if (!d) return fail("'" + path.string() + "': " + d.error().message);
  return d;
}

Expected<std::string> encode_model(const Model& model) {
  if (auto r = validate(model); !r) return fail("invalid model: " + r.error().message);
  return to_pb(model).SerializeAsString();
}

Expected<Model> decode_model(std::string_view bytes) {
  auto m = parse<pb::Model>(bytes, "model");
  if (!m) return tl::unexpected(m.error());
  if (m->version() != kModelVersion)
    return fail("model version " + std::to_string(m->version()) + ", this build reads version " +
                std::to_string(kModelVersion));
  if (m->joint_count() != static_cast<uint32_t>(m->joints_size()))
    return fail("truncated model: it holds " + std::to_string(m->joints_size()) +
                " joints, its count says " + std::to_string(m->joint_count()));
  Model model = from_pb(*m);
  if (auto r = validate(model); !r) return fail("invalid model: " + r.error().message);
  return model;
}

Expected<void> save_model(const std::filesystem::path& path, const Model& model) {
  auto bytes = encode_model(model);
  if (!bytes) return fail("'" + path.string() + "': " + bytes.error().message);
  return write_file(path, *bytes);
}

Expected<Model> load_model(const std::filesystem::path& path) {
  auto bytes = read_file(path);
  if (!bytes) return tl::unexpected(bytes.error());
  auto m = decode_model(*bytes);
  if (!m) return fail("'" + path.string() + "': " + m.error().message);
  return m;
}

}  // namespace mimic::learning
