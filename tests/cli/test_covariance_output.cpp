// `form run --covariance` writes one covariance row per trajectory row, with the same stamps,
// symmetric positive definite; without the flag no covariance file is written and the
// trajectories are the same bytes.
#include <Eigen/Eigenvalues>

#include "cli/cli_fixture.hpp"
#include "form_io/covariance_io.hpp"

namespace {

using namespace form_cli_test;

TEST(CovarianceOutput, RunWritesCovariancesBesideTheTrajectories) {
  const fs::path dir = fresh_dir("covariance");
  const int n = write_kitti_sequence(dir / "seq", small_sequence());
  const CliResult on = run_form("run " + (dir / "seq").string() + " -q -j 1 --covariance -o " + (dir / "on").string());
  ASSERT_EQ(on.code, 0) << on.err;
  const CliResult off = run_form("run " + (dir / "seq").string() + " -q -j 1 -o " + (dir / "off").string());
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_FALSE(fs::exists(dir / "off" / "poses_causal_cov.csv"));
  for (const char* kind : {"causal", "smoothed"}) {
    const std::string tum = std::string("poses_") + kind + ".tum";
    EXPECT_EQ(slurp(dir / "on" / tum), slurp(dir / "off" / tum)) << kind;
    const form::io::Trajectory t = form::io::read_trajectory((dir / "on" / tum).string(), form::io::TrajectoryFormat::Tum);
    const auto cov = form::io::read_covariances((dir / "on" / (std::string("poses_") + kind + "_cov.csv")).string());
    ASSERT_EQ(static_cast<int>(cov.size()), n) << kind;
    ASSERT_EQ(t.size(), cov.size()) << kind;
    for (size_t i = 0; i < cov.size(); ++i) {
      EXPECT_EQ(cov[i].stamp, t[i].stamp) << kind << " row " << i;
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<form::Matrix6d>(cov[i].covariance).eigenvalues().minCoeff(), 0)
          << kind << " row " << i;
    }
  }
  // A malformed file is reported with its line.
  std::ofstream(dir / "bad.csv") << slurp(dir / "on" / "poses_causal_cov.csv").substr(0, 400) << "x,1\n";
  try {
    form::io::read_covariances((dir / "bad.csv").string());
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
