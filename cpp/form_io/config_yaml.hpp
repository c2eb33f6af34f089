#pragma once
// form::Config as YAML, with the library's (evalio-compatible) parameter names.
#include <string>

#include "form/config.hpp"

namespace form::io {

// Every parameter with one comment line each; `config` supplies the values.
std::string config_to_yaml(const form::Config& config);

// Starts from `base` and overrides the keys present. Unknown keys and wrong types are
// errors naming the key (and the file, via `origin`). Throws form::Error.
form::Config config_from_yaml(const std::string& text, const std::string& origin = "config",
                              const form::Config& base = form::Config());
form::Config load_config(const std::string& path, const form::Config& base = form::Config());
void save_config(const std::string& path, const form::Config& config);

}  // namespace form::io
