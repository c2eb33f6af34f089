// `form`: FORM LiDAR odometry from the command line.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"form: Fixed-Lag Odometry with Reparative Mapping for rotating LiDARs", "form"};
  app.set_version_flag("--version", std::string("form ") + FORM_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Start with `form demo` (simulated data, no download), then `form run PATH` on a recording.\n"
      "`form COMMAND --help` shows each command's options and examples.");
  form::cli::add_demo_command(app);
  form::cli::add_run_command(app);
  form::cli::add_simulate_command(app);
  form::cli::add_eval_command(app);
  form::cli::add_config_command(app);
  form::cli::add_report_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "form: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
