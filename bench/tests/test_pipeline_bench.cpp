// The pipeline benchmark's ablation inputs: simulated dataset specs, --variant overrides
// (parsed like a --config file), and one end-to-end run of the binary on a 2 s sequence.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "form/error.hpp"
#include "pipeline/datasets.hpp"
#include "pipeline/variants.hpp"
#include "run_binary.hpp"

namespace fb = form::bench;
namespace fs = std::filesystem;

namespace {

using form_test::slurp;

form_test::RunResult run_bench(const std::string& args) {
  return form_test::run_binary(FORM_PIPELINE_BENCH_PATH, args, "form_pipeline_bench_test");
}

}  // namespace

TEST(PipelineBenchDatasets, SimulatedSpecWithOptions) {
  const fb::DatasetSpec d = fb::parse_dataset("sim:forest/hdl64/atv:2.5s:nodistortion:objects=10:outliers=0.02:seed=7");
  EXPECT_TRUE(d.simulated);
  EXPECT_EQ(d.scene, "forest");
  EXPECT_EQ(d.sensor, "hdl64");
  EXPECT_EQ(d.motion, "atv");
  EXPECT_DOUBLE_EQ(d.duration_s, 2.5);
  EXPECT_FALSE(d.distortion);
  EXPECT_EQ(d.moving_objects, 10);
  EXPECT_DOUBLE_EQ(d.outlier_rate, 0.02);
  EXPECT_EQ(d.seed, 7u);
  EXPECT_EQ(d.name, "sim:forest/hdl64/atv:2.5s:nodistortion:objects=10:outliers=0.02:seed=7");

  const fb::DatasetSpec plain = fb::parse_dataset("sim:urban/vlp16/car");
  EXPECT_DOUBLE_EQ(plain.duration_s, 10.0);
  EXPECT_TRUE(plain.distortion);
  EXPECT_EQ(plain.moving_objects, 0);
  EXPECT_LT(plain.outlier_rate, 0.0);
  EXPECT_EQ(plain.seed, 1u);
  EXPECT_DOUBLE_EQ(plain.rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(fb::parse_dataset("sim:urban/vlp16/car:hz=5").rate_hz, 5.0);
}

TEST(PipelineBenchDatasets, KnownNamesStillWorkAndTakeOptions) {
  const std::vector<fb::DatasetSpec> ds = fb::parse_datasets("sim-hdl64,sim-vlp16:seed=3");
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_EQ(ds[0].name, "sim-hdl64");
  EXPECT_EQ(ds[0].cols, 1024);
  EXPECT_EQ(ds[1].sensor, "vlp16");
  EXPECT_EQ(ds[1].seed, 3u);
  EXPECT_EQ(fb::parse_datasets("all").size(), fb::known_datasets().size());
}

TEST(PipelineBenchDatasets, BadSpecsNameTheProblem) {
  const auto message = [](const std::string& s) {
    try {
      fb::parse_dataset(s);
    } catch (const form::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("sim:mars/vlp16/car").find("unknown scene 'mars'"), std::string::npos);
  EXPECT_NE(message("sim:urban/vlp17/car").find("unknown sensor 'vlp17'"), std::string::npos);
  EXPECT_NE(message("sim:urban/vlp16").find("SCENE/SENSOR/MOTION"), std::string::npos);
  EXPECT_NE(message("sim:urban/vlp16/car:fast").find("unknown option 'fast'"), std::string::npos);
  EXPECT_NE(message("sim:urban/vlp16/car:objects=x").find("needs a number"), std::string::npos);
  EXPECT_NE(message("sim:urban/vlp16/car:seed=-1").find("needs a number"), std::string::npos);
  EXPECT_NE(message("sim:urban/vlp16/car:hz=0").find("hz must be in (0, 100]"), std::string::npos);
  EXPECT_NE(message("kitti:seed=2").find("real data take only cols=N"), std::string::npos);
  EXPECT_NE(message("sim-nothing").find("unknown dataset"), std::string::npos);
}

TEST(PipelineBenchVariants, OverridesChangeTheConfig) {
  const form::Config base;
  const fb::Variant off = fb::parse_variant("off:deskew=false,robust_kernel=cauchy,time_budget_ms=70,max_num_rematches=5");
  EXPECT_EQ(off.name, "off");
  ASSERT_EQ(off.overrides.size(), 4u);
  const form::Config c = fb::apply_variant(off, base);
  EXPECT_TRUE(base.deskew);
  EXPECT_FALSE(c.deskew);
  EXPECT_EQ(c.robust_kernel, form::RobustKernel::Cauchy);
  EXPECT_DOUBLE_EQ(c.time_budget_ms, 70.0);
  EXPECT_EQ(c.max_num_rematches, 5);
  const std::vector<std::string> diff = fb::config_diff(base, c);
  ASSERT_EQ(diff.size(), 4u);
  EXPECT_NE(std::find(diff.begin(), diff.end(), "deskew: true -> false"), diff.end());

  const fb::Variant on = fb::parse_variant("on");
  EXPECT_TRUE(on.overrides.empty());
  EXPECT_TRUE(fb::config_diff(base, fb::apply_variant(on, base)).empty());
}

TEST(PipelineBenchVariants, BadOverridesAreErrors) {
  const form::Config base;
  EXPECT_THROW(fb::parse_variant(":deskew=false"), form::Error);
  EXPECT_THROW(fb::parse_variant("x:deskew"), form::Error);
  EXPECT_THROW(fb::parse_variant("x:"), form::Error);
  EXPECT_THROW(fb::parse_variant("x:Deskew=false"), form::Error);
  try {
    fb::apply_variant(fb::parse_variant("x:no_such_key=1"), base);
    FAIL() << "no error";
  } catch (const form::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'no_such_key'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fb::apply_variant(fb::parse_variant("x:deskew=maybe"), base), form::Error);
  EXPECT_THROW(fb::apply_variant(fb::parse_variant("x:max_num_rematches=1.5"), base), form::Error);
  EXPECT_THROW(fb::apply_variant(fb::parse_variant("x:robust_kernel=tukey"), base), form::Error);
  EXPECT_THROW(fb::apply_variant(fb::parse_variant("x:max_num_rematches=-3"), base), form::Error);  // validate()
}

// The binary on a 2 s VLP-16 drive with two variants: both run, the override shows, the JSON
// holds the variant; a bad key fails before any data is made.
TEST(PipelineBenchBinary, TwoVariantsOnATinySequence) {
  const fs::path json = fs::temp_directory_path() / ("form_pipeline_bench_test_" + std::to_string(::getpid()) + ".json");
  const form_test::RunResult r = run_bench("--datasets sim:urban/vlp16/car:2s --threads 1 --variant on --variant off:deskew=false --json " +
                          json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("variant on: the base config"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("variant off: deskew: true -> false"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("Variants ("), std::string::npos) << r.out;
  const nlohmann::json doc = nlohmann::json::parse(slurp(json));
  fs::remove(json);
  ASSERT_EQ(doc.at("results").size(), 2u);
  EXPECT_EQ(doc["results"][0]["variant"], "on");
  EXPECT_EQ(doc["results"][1]["variant"], "off");
  EXPECT_EQ(doc["results"][0]["dataset"], "sim:urban/vlp16/car:2s");
  EXPECT_EQ(doc["results"][0]["metrics"]["scans"], 20);
  EXPECT_EQ(doc["variants"][1]["changes"][0], "deskew: true -> false");
  // Distorted data: deskew on and off give different trajectories.
  EXPECT_NE(doc["results"][0]["metrics"]["ate_causal_m"], doc["results"][1]["metrics"]["ate_causal_m"]);

  const form_test::RunResult bad = run_bench("--datasets sim:urban/vlp16/car:2s --threads 1 --variant on --variant off:deskw=false");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--variant off: unknown parameter 'deskw'"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.out.find("Variants"), std::string::npos);
}
