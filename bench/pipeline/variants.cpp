#include "variants.hpp"

#include <map>
#include <sstream>

#include "form/error.hpp"
#include "form_io/config_yaml.hpp"

namespace form::bench {
namespace {

bool is_key(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

// Parameter name -> value text, from config_to_yaml (comment lines skipped).
std::map<std::string, std::string> yaml_values(const Config& c) {
  std::map<std::string, std::string> out;
  std::stringstream ss(io::config_to_yaml(c));
  std::string line;
  while (std::getline(ss, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t colon = line.find(": ");
    if (colon != std::string::npos) out[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return out;
}

}  // namespace

Variant parse_variant(const std::string& text) {
  const size_t colon = text.find(':');
  Variant v;
  v.name = text.substr(0, colon);
  if (v.name.empty()) throw form::Error("--variant '" + text + "': expected NAME or NAME:key=value,key=value");
  if (colon == std::string::npos) return v;
  std::stringstream ss(text.substr(colon + 1));
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq + 1 == item.size())
      throw form::Error("--variant " + v.name + ": '" + item + "' is not key=value");
    const std::string key = item.substr(0, eq);
    if (!is_key(key)) throw form::Error("--variant " + v.name + ": '" + key + "' is not a parameter name");
    const std::string value = item.substr(eq + 1);
    if (value.find_first_of("\"\\\n") != std::string::npos)
      throw form::Error("--variant " + v.name + ": value of '" + key + "' holds a quote, backslash or newline");
    v.overrides.emplace_back(key, value);
  }
  if (v.overrides.empty()) throw form::Error("--variant '" + text + "': no key=value after ':'");
  return v;
}

Config apply_variant(const Variant& variant, const Config& base) {
  if (variant.overrides.empty()) return base;
  // The same parser as `form run --config`, so every parameter and its checks apply.
  std::string yaml;
  for (const auto& [key, value] : variant.overrides) yaml += key + ": \"" + value + "\"\n";
  return io::config_from_yaml(yaml, "--variant " + variant.name, base);
}

std::vector<std::string> config_diff(const Config& from, const Config& to) {
  const std::map<std::string, std::string> a = yaml_values(from), b = yaml_values(to);
  std::vector<std::string> out;
  for (const auto& [key, value] : b) {
    const auto it = a.find(key);
    if (it == a.end() || it->second != value) out.push_back(key + ": " + (it == a.end() ? "?" : it->second) + " -> " + value);
  }
  return out;
}

}  // namespace form::bench
