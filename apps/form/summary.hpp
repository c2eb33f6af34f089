#pragma once
#include <string>
#include <vector>

#include "form/config.hpp"
#include "run_pipeline.hpp"

namespace form::cli {

// The end-of-run summary: scans, rate excluding I/O, features per scan, failures.
std::vector<std::string> summary_lines(const RunResult& result, const form::Config& config);

}  // namespace form::cli
