// form_pipeline_bench: the whole FORM pipeline over real and simulated datasets, timed
// per scan with I/O excluded, for several thread counts; a table, a JSON file, and
// the ratios against an earlier JSON file.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include "datasets.hpp"
#include "form/error.hpp"
#include "form_io/config_yaml.hpp"
#include "measure.hpp"
#include "summary.hpp"
#include "variants.hpp"

namespace fb = form::bench;

namespace {

struct Options {
  std::string datasets = "all";
  std::string threads = "1,2";
  int scans = 0;
  int repeat = 1;
  bool stream = false;
  bool long_mode = false;
  int long_scans = 3000;
  std::string json, compare, label = "current", config, merge;
  bool quiet = false;
  bool list = false;
  std::string perf_ctl;
  std::vector<std::string> variants;  // "NAME[:key=value,...]"
};

// A variant with its config (the base one when no --variant is given: an unnamed variant).
struct VariantConfig {
  std::string name;
  form::Config config;
};

std::vector<VariantConfig> variant_configs(const Options& o, const form::Config& base) {
  if (o.variants.empty()) return {{"", base}};
  std::vector<VariantConfig> out;
  for (const std::string& text : o.variants) {
    const fb::Variant v = fb::parse_variant(text);
    for (const VariantConfig& x : out)
      if (x.name == v.name) throw form::Error("--variant " + v.name + ": given twice");
    out.push_back({v.name, fb::apply_variant(v, base)});
  }
  if (!o.quiet) {
    for (const VariantConfig& v : out) {
      const std::vector<std::string> diff = fb::config_diff(base, v.config);
      std::string text;
      for (const std::string& d : diff) text += (text.empty() ? "" : ", ") + d;
      fmt::print(stderr, "variant {}: {}\n", v.name, diff.empty() ? "the base config" : text);
    }
  }
  return out;
}

// `perf record --control fifo:CTL -D -1` starts disabled; the benchmark enables it around
// the timed runs only, so profiles leave out loading and simulation.
class PerfControl {
 public:
  explicit PerfControl(const std::string& fifo) {
    if (!fifo.empty()) out_.open(fifo);
    if (!fifo.empty() && !out_) throw form::Error(fifo + ": cannot open the perf control FIFO");
  }
  void set(bool on) {
    if (out_.is_open()) out_ << (on ? "enable" : "disable") << std::endl;
  }

 private:
  std::ofstream out_;
};

std::vector<int> parse_ints(const std::string& list) {
  std::vector<int> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    try {
      out.push_back(std::stoi(item));
    } catch (const std::exception&) {
      throw form::Error("--threads: '" + item + "' is not a number");
    }
    if (out.back() < 1) throw form::Error("--threads: thread counts must be >= 1");
  }
  if (out.empty()) throw form::Error("--threads: no thread count given");
  return out;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = -1.0;
  in >> l;
  return l;
}

double total_ms(const fb::RunRecord& r) {
  double total = 0.0;
  for (double v : r.wall_ms) total += v;
  return total;
}

// Keeps the fastest run (by total time): on a shared machine the minimum is the least
// disturbed figure. The peak RSS is the largest of all runs.
void keep_best(std::optional<fb::RunRecord>& best, fb::RunRecord r) {
  if (!best) {
    best = std::move(r);
    return;
  }
  const double peak = std::max(best->rss_peak_mib, r.rss_peak_mib);
  if (total_ms(r) < total_ms(*best)) best = std::move(r);
  best->rss_peak_mib = peak;
}

std::vector<fb::Result> run_datasets(const Options& o, const form::Config& base) {
  std::vector<fb::Result> results;
  PerfControl perf(o.perf_ctl);
  const std::vector<int> threads = parse_ints(o.threads);
  const std::vector<VariantConfig> variants = variant_configs(o, base);
  const auto config_for = [&](const VariantConfig& v, int t) {
    form::Config c = v.config;
    c.num_threads = t;
    return c;
  };
  for (const fb::DatasetSpec& spec : fb::parse_datasets(o.datasets)) {
    std::string why;
    std::unique_ptr<fb::Feed> feed = fb::open_feed(spec, o.scans, &why);
    if (!feed) {
      fmt::print(stderr, "{}: skipped ({})\n", spec.name, why);
      continue;
    }
    if (o.stream) {
      const form::io::Trajectory gt = feed->ground_truth();
      const std::string description = feed->description();
      bool first = true;
      for (int t : threads) {
        for (const VariantConfig& v : variants) {
          if (!first) feed = fb::open_feed(spec, o.scans, &why);
          first = false;
          if (!o.quiet)
            fmt::print(stderr, "{}: {} (streamed), {} thread(s){}\n", spec.name, description, t,
                       v.name.empty() ? "" : ", variant " + v.name);
          const fb::RunRecord r = fb::run_streamed(*feed, config_for(v, t));
          if (r.skipped > 0) fmt::print(stderr, "{}: {} scans skipped, first: {}\n", spec.name, r.skipped, r.first_error);
          results.push_back({spec.name, description, t, v.name, fb::summarize(r, gt, 0.0), r.wall_ms});
        }
      }
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    fb::LoadedDataset data = fb::load_all(spec, *feed);
    feed.reset();  // the simulator's scene is not part of what is measured
    if (!o.quiet) {
      fmt::print(stderr, "{}: {} loaded in {:.1f} s ({:.0f} MiB held)\n", spec.name, data.description,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), data.input_mib);
    }
    // Repeats outermost, then threads, then variants: runs of all variants alternate, so
    // a change of machine load hits them alike.
    std::vector<std::optional<fb::RunRecord>> best(threads.size() * variants.size());
    for (int rep = 0; rep < o.repeat; ++rep) {
      for (size_t ti = 0; ti < threads.size(); ++ti) {
        for (size_t vi = 0; vi < variants.size(); ++vi) {
          perf.set(true);
          fb::RunRecord r = fb::run_loaded(data.scans, config_for(variants[vi], threads[ti]));
          perf.set(false);
          if (!o.quiet && !variants[vi].name.empty()) {
            fmt::print(stderr, "  {} thread(s), {} (run {}): {:.2f} Hz\n", threads[ti], variants[vi].name, rep + 1,
                       1000.0 * static_cast<double>(r.wall_ms.size()) / total_ms(r));
          }
          keep_best(best[ti * variants.size() + vi], std::move(r));
        }
      }
    }
    for (size_t ti = 0; ti < threads.size(); ++ti) {
      for (size_t vi = 0; vi < variants.size(); ++vi) {
        const fb::RunRecord& r = *best[ti * variants.size() + vi];
        if (r.skipped > 0) fmt::print(stderr, "{}: {} scans skipped, first: {}\n", spec.name, r.skipped, r.first_error);
        fb::Result res{spec.name, data.description, threads[ti], variants[vi].name,
                       fb::summarize(r, data.ground_truth, data.input_mib), r.wall_ms};
        if (!o.quiet && variants[vi].name.empty()) {
          fmt::print(stderr, "  {} thread(s): {:.2f} Hz, median {:.1f} ms\n", threads[ti], res.value("hz"),
                     res.value("ms_median"));
        }
        results.push_back(std::move(res));
      }
    }
  }
  return results;
}

// Cost over sequence length: median ms/scan around scans 100, n/2 and n, streamed.
std::vector<fb::Result> run_long(const Options& o, const form::Config& base) {
  std::vector<fb::Result> results;
  const fb::DatasetSpec spec = fb::long_dataset(o.long_scans);
  for (int t : parse_ints(o.threads)) {
    std::string why;
    std::unique_ptr<fb::Feed> feed = fb::open_feed(spec, o.long_scans, &why);
    const form::io::Trajectory gt = feed->ground_truth();
    if (!o.quiet) fmt::print(stderr, "{}: {}, {} thread(s), streamed\n", spec.name, feed->description(), t);
    form::Config c = base;
    c.num_threads = t;
    const fb::RunRecord r = fb::run_streamed(*feed, c, o.quiet ? 0 : 500);
    fb::Metrics m = fb::summarize(r, gt, 0.0);
    const size_t n = r.wall_ms.size();
    const auto around = [&](size_t centre) {
      const size_t b = centre >= 50 ? centre - 50 : 0;
      return fb::median_of(r.wall_ms, b, b + 100);
    };
    const double early = around(100), mid = around(n / 2), late = around(n >= 50 ? n - 50 : 0);
    m.emplace_back("ms_median_at_100", early);
    m.emplace_back("ms_median_at_mid", mid);
    m.emplace_back("ms_median_at_end", late);
    m.emplace_back("end_over_100", late / early);
    results.push_back({spec.name, feed->description(), t, "", m, r.wall_ms});
  }
  return results;
}

void print_long(const std::vector<fb::Result>& results) {
  fmt::print("\nCost over sequence length (median ms/scan of 100 scans around each point)\n");
  fmt::print("{:<16} {:>3} {:>7} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "dataset", "thr", "scans", "at 100", "at mid",
             "at end", "end/100", "RSS peak");
  for (const fb::Result& r : results) {
    fmt::print("{:<16} {:>3} {:>7.0f} {:>9.2f} {:>9.2f} {:>9.2f} {:>9.3f} {:>9.1f}\n", r.dataset, r.threads,
               r.value("scans"), r.value("ms_median_at_100"), r.value("ms_median_at_mid"),
               r.value("ms_median_at_end"), r.value("end_over_100"), r.value("rss_peak_mib"));
  }
}

void run(const Options& o) {
  form::Config base;
  if (!o.config.empty()) base = form::io::load_config(o.config);
  std::vector<fb::Result> results;
  std::string label = o.label;
  if (!o.merge.empty()) {
    // No run: the union of earlier result files (later files win on the same dataset and threads).
    std::stringstream ss(o.merge);
    std::string path;
    while (std::getline(ss, path, ',')) {
      const nlohmann::json doc = fb::read_json_file(path);
      if (label == "current") label = doc.value("label", label);
      for (fb::Result& r : fb::results_of(doc)) {
        std::erase_if(results, [&](const fb::Result& x) {
          return x.dataset == r.dataset && x.threads == r.threads && x.variant == r.variant;
        });
        results.push_back(std::move(r));
      }
    }
  } else {
    results = run_datasets(o, base);
    if (o.long_mode) {
      std::vector<fb::Result> l = run_long(o, base);
      results.insert(results.end(), l.begin(), l.end());
    }
  }

  std::vector<fb::Result> main_results, long_results;
  for (const fb::Result& r : results) (r.dataset.rfind("sim-long", 0) == 0 ? long_results : main_results).push_back(r);
  if (o.merge.empty()) {
    fmt::print("\nform pipeline benchmark [{}], {} hardware threads, load average {:.2f} (shared machine: compare "
               "ratios within one run)\n\n",
               label, std::thread::hardware_concurrency(), load_average());
  } else {
    fmt::print("\nform pipeline benchmark [{}], merged from {}\n\n", label, o.merge);
  }
  if (!main_results.empty()) fmt::print("{}", fb::results_table(main_results));
  bool any_variant = false;
  for (const fb::Result& r : main_results) any_variant = any_variant || !r.variant.empty();
  if (any_variant) fmt::print("\n{}", fb::variants_table(main_results));
  if (!long_results.empty()) print_long(long_results);

  if (!o.json.empty()) {
    nlohmann::json extra = {{"started_utc", utc_now()},
                            {"hardware_threads", std::thread::hardware_concurrency()},
                            {"load_average", load_average()},
                            {"streamed", o.stream},
                            {"repeat", o.repeat},
                            {"config", form::io::config_to_yaml(base)}};
    if (!o.variants.empty()) {
      // Each variant's overrides as given and the resulting changes to the base config.
      nlohmann::json vs = nlohmann::json::array();
      for (const std::string& text : o.variants) {
        const fb::Variant v = fb::parse_variant(text);
        nlohmann::json overrides = nlohmann::json::object();
        for (const auto& [k, val] : v.overrides) overrides[k] = val;
        vs.push_back({{"name", v.name},
                      {"overrides", overrides},
                      {"changes", fb::config_diff(base, fb::apply_variant(v, base))}});
      }
      extra["variants"] = vs;
    }
    fb::write_json_file(o.json, fb::make_document(results, label, extra));
    fmt::print("\nwrote {}\n", o.json);
  }
  if (!o.compare.empty()) {
    const nlohmann::json old = fb::read_json_file(o.compare);
    fmt::print("\n{}", fb::compare_table(results, fb::results_of(old), label, old.value("label", o.compare)));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("form_pipeline_bench: the FORM pipeline timed on real and simulated datasets (I/O excluded)");
  Options o;
  std::string known;
  for (const fb::DatasetSpec& d : fb::known_datasets()) known += (known.empty() ? "" : ", ") + d.name;
  app.add_option("--datasets", o.datasets,
                 "Comma-separated datasets, or all (" + known +
                     "), or simulated specs sim:SCENE/SENSOR/MOTION[:15s][:nodistortion][:cw][:start=DEG][:objects=N][:outliers=P][:hz=N]"
                     "[:seed=N][:cols=N] (10 s by default; the known sim-* names take the same options)")
      ->capture_default_str();
  app.add_option("--threads", o.threads, "Comma-separated thread counts")->capture_default_str();
  app.add_option("--scans", o.scans, "Use at most N scans of each dataset (0 = all)")->capture_default_str();
  app.add_option("--repeat", o.repeat, "Runs per dataset and thread count; the fastest is kept")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_flag("--stream", o.stream,
               "Generate/read each scan just before registering it instead of loading all first "
               "(memory then excludes the held dataset; timing still excludes I/O)");
  app.add_flag("--long", o.long_mode, "Also run the long simulated sequence (cost over sequence length)");
  app.add_option("--long-scans", o.long_scans, "Scans of the long sequence")->check(CLI::Range(200, 100000))
      ->capture_default_str();
  app.add_option("--config", o.config, "Pipeline parameters (YAML, as form config writes)");
  app.add_option("--variant", o.variants,
                 "NAME[:key=value,key=value]: run every dataset once per variant (repeatable; the base config "
                 "with these parameters, YAML names as in `form config`); a table with ratios to the first");
  app.add_option("--json", o.json, "Write the results to this JSON file");
  app.add_option("--compare", o.compare, "Print ratios new / old against this earlier JSON result");
  app.add_option("--label", o.label, "Name of this build in the JSON and the comparison (e.g. a git sha)");
  app.add_option("--merge", o.merge, "Do not run: print (and with --json, write) the union of these JSON files");
  app.add_flag("-q,--quiet", o.quiet, "No progress lines on stderr");
  app.add_flag("--list-datasets", o.list, "Print the dataset names, comma-separated, and exit");
  app.add_option("--perf-ctl", o.perf_ctl,
                 "perf control FIFO: profile only the timed runs "
                 "(perf record --control fifo:CTL -D -1 -- form_pipeline_bench --perf-ctl CTL ...)");
  app.footer(
      "Examples:\n"
      "  form_pipeline_bench                                  # every dataset, 1 and 2 threads\n"
      "  form_pipeline_bench --datasets kitti --threads 2 --json now.json --compare bench/results/baseline.json\n"
      "  form_pipeline_bench --datasets sim-vlp16 --scans 50 --repeat 3\n"
      "  form_pipeline_bench --datasets kitti --stream --threads 1   # peak RSS without the held dataset\n"
      "  form_pipeline_bench --datasets sim-vlp16 --threads 1 --long  # ms/scan at scan 100 vs 3000\n"
      "  form_pipeline_bench --merge a.json,b.json --compare old.json\n"
      "  form_pipeline_bench --datasets sim:urban/hdl64/car,sim:urban/hdl64/car:nodistortion:seed=2 --threads 1 \\\n"
      "      --variant on --variant off:deskew=false      # ablation: variants alternate per dataset\n"
      "scripts/bench.sh wraps this (Release build, results in bench/results/, --against REV).");
  try {
    app.parse(argc, argv);
    if (o.list) {
      std::string names;
      for (const fb::DatasetSpec& d : fb::known_datasets()) names += (names.empty() ? "" : ",") + d.name;
      fmt::print("{}\n", names);
      return 0;
    }
    run(o);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "form_pipeline_bench: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
