#pragma once
// Ablation variants of the pipeline benchmark: named sets of config overrides, given as
// "NAME:key=value,key=value" with the YAML (evalio) parameter names of `form config`.
#include <string>
#include <utility>
#include <vector>

#include "form/config.hpp"

namespace form::bench {

struct Variant {
  std::string name;
  std::vector<std::pair<std::string, std::string>> overrides;  // in the order given
};

// "NAME" (no override: the base config) or "NAME:key=value,key=value". Throws form::Error
// on an empty name, a missing '=' or a malformed key; the keys themselves are checked by
// apply_variant.
Variant parse_variant(const std::string& text);

// `base` with the variant's overrides, parsed and validated like a `--config` YAML file
// (form_io/config_yaml.hpp): an unknown key, a wrong type or an invalid value throws
// form::Error naming the variant and the key.
Config apply_variant(const Variant& variant, const Config& base);

// "key: old -> new" for every parameter that differs between the two configs (YAML names and
// text), one per entry; empty when they are equal.
std::vector<std::string> config_diff(const Config& from, const Config& to);

}  // namespace form::bench
