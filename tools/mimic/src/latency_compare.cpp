// `mimic latency compare a.json b.json ...`: several `mimic latency` JSON summaries side by side
// (table, Markdown, one CDF PNG per hop with a curve per run). The comparison itself is
// mimic_latency's compare() (tools/mimic/latency); this file reads the inputs, prints and writes.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "commands.hpp"
#include "mimic/core/log.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/latency/compare.hpp"
#include "mimic/plot/plot.hpp"

namespace mimic::cli {
namespace {

using latency::HopName;
using latency::Run;
using nlohmann::json;

struct CompareConfig {
  std::vector<std::string> inputs;
  std::vector<std::string> labels;
  std::string markdown;
  std::string cdf_png;
  template <class V>
  void visit(V& v) {
    v("inputs", inputs,
      "summary JSON files of `mimic latency` (positional arguments of `compare`)");
    v("labels", labels, "column names, one per input ([] = each summary's label)");
    v("markdown", markdown, "also write the tables as Markdown here (\"\" = no file)");
    v("cdf_png", cdf_png, "write one CDF panel per hop with a curve per run here (\"\" = no plot)");
  }
};

class CompareNode {
 public:
  static constexpr const char* kName = "latency compare";
  static constexpr const char* kDescription =
      "mimic latency compare a.json b.json ...: side-by-side table (and Markdown, combined CDF "
      "PNG) of `mimic latency` "
      "summaries.";
  using Config = CompareConfig;

  void configure(const Config& cfg, Context&) {
    cfg_ = cfg;
    auto runs = latency::load_runs(cfg.inputs, cfg.labels);
    if (!runs) throw config::ConfigError(runs.error().message);
    runs_ = std::move(*runs);
  }
  void activate(Context&) {}
  StepResult step(Context&) {
    const latency::Comparison c = latency::compare(runs_);
    std::printf("%s", c.text.c_str());
    if (!cfg_.markdown.empty()) {
      std::ofstream f(cfg_.markdown);
      f << c.markdown;
      if (!f) throw std::runtime_error("cannot write " + cfg_.markdown);
      std::printf("markdown: %s\n", cfg_.markdown.c_str());
    }
    if (!cfg_.cdf_png.empty()) write_cdf(c.hops);
    std::fflush(stdout);
    return StepResult::done;
  }
  void deactivate(Context&) {}

 private:
  void write_cdf(const std::vector<HopName>& names) {
    std::vector<plot::Raster> panels;
    for (const auto& [n, k] : names) {
      plot::Plot p(1000, 300);
      double hi = 0;
      for (size_t i = 0; i < runs_.size(); ++i) {
        const json* h = latency::find_hop(runs_[i], n);
        if (!h || !h->contains("cdf_ms") || !(*h)["cdf_ms"].is_array() || (*h)["cdf_ms"].size() < 2)
          continue;
        std::vector<double> x, y;
        const auto& q = (*h)["cdf_ms"];
        for (size_t a = 0; a < q.size(); ++a) {
          if (!q[a].is_number()) continue;
          x.push_back(q[a].get<double>());
          y.push_back(static_cast<double>(a) / static_cast<double>(q.size() - 1));
        }
        if (x.size() < 2) continue;
        hi = std::max(hi, x[x.size() * 99 / 100]);
        plot::SeriesStyle st;
        st.color = plot::Plot::palette(i);
        p.add_series(runs_[i].label, x, y, st);
      }
      if (p.series_count() == 0) continue;
      p.set_title(n + (k == "end_to_end" ? " (end to end)" : "") + ": CDF per run")
          .set_x_label("latency [ms]")
          .set_y_label("fraction")
          .set_y_range(0, 1.02)
          .set_x_range(0, hi > 0 ? hi * 1.1 : 1);
      auto r = p.render();
      if (!r) {
        log().warn("compare plot {}: {}", n, r.error().message);
        continue;
      }
      panels.push_back(std::move(*r));
    }
    if (panels.empty()) {
      std::printf("CDF: no data to plot, %s not written\n", cfg_.cdf_png.c_str());
      return;
    }
    if (auto ok = plot::write_png_column(cfg_.cdf_png, panels))
      std::printf("CDF: %s\n", cfg_.cdf_png.c_str());
    else
      throw std::runtime_error(ok.error().message);
  }

  Config cfg_;
  std::vector<Run> runs_;
};

}  // namespace

int latency_compare_main(int argc, char** argv) {
  // `compare a.json b.json [options]`: the leading non-option arguments are the inputs.
  std::vector<std::string> args{"mimic latency compare"};
  std::vector<std::string> inputs;
  int i = 2;
  for (; i < argc && argv[i][0] != '-'; ++i) inputs.emplace_back(argv[i]);
  for (; i < argc; ++i) args.emplace_back(argv[i]);
  if (!inputs.empty()) {
    std::string list = "inputs=[";
    for (size_t k = 0; k < inputs.size(); ++k) list += (k ? "," : "") + json(inputs[k]).dump();
    list += "]";
    args.insert(args.begin() + 1, {"--set", list});
  }
  // no DDS traffic beyond this host's loopback
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  return run<CompareNode>(static_cast<int>(args.size()), av.data());
}

}  // namespace mimic::cli
