// `form config`: the defaults (or a file's values) as YAML, one comment per parameter.
#include <fmt/core.h>

#include "commands.hpp"
#include "form_io/config_yaml.hpp"

namespace form::cli {

void add_config_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("config", "Print the configuration as YAML (defaults, or a file merged on them)");
  sub->add_option("file", *file, "YAML config to check and print merged with the defaults");
  sub->footer(
      "Examples:\n"
      "  form config > my.yaml      # edit, then: form run DATA -c my.yaml\n"
      "  form config my.yaml        # validate a config");
  sub->callback([file] {
    const Config c = file->empty() ? Config() : io::load_config(*file);
    fmt::print("{}", io::config_to_yaml(c));
  });
}

}  // namespace form::cli
