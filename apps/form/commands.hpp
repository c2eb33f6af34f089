#pragma once
// Each subcommand of the `form` tool lives in its own cmd_<name>.cpp and registers
// itself on the app here. A command's callback throws on failure; main() turns that
// into a one-line error on stderr and a non-zero exit.
#include <CLI/CLI.hpp>

namespace form::cli {

void add_simulate_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_config_command(CLI::App& app);
void add_report_command(CLI::App& app);

}  // namespace form::cli
