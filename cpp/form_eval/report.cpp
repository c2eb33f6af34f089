#include "form_eval/report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "form/error.hpp"

namespace form::eval {
namespace {

std::string number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }
std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("null"); }
std::string table_number(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("nan"); }

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// CSV field, quoted when it holds a separator or quote.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

bool has_run_info(const std::vector<EvalReport>& reports) {
  return std::any_of(reports.begin(), reports.end(),
                     [](const EvalReport& r) { return std::isfinite(r.hz) || !r.status.empty(); });
}

void check_same_windows(const std::vector<EvalReport>& reports) {
  for (const EvalReport& r : reports) {
    if (r.rte.size() != reports.front().rte.size()) throw form::Error("reports use different RTE windows");
    for (std::size_t k = 0; k < r.rte.size(); ++k) {
      if (r.rte[k].window_m != reports.front().rte[k].window_m) {
        throw form::Error("reports use different RTE windows");
      }
    }
  }
}

}  // namespace

RunStatus classify(bool completed, double rte_trans_m, double hz, double sensor_rate_hz) {
  if (!completed || std::isnan(rte_trans_m)) return RunStatus::Failed;
  if (hz < sensor_rate_hz - 0.5) return RunStatus::Slow;
  return RunStatus::Ok;
}

std::string to_string(RunStatus status) {
  switch (status) {
    case RunStatus::Ok: return "ok";
    case RunStatus::Slow: return "slow";
    case RunStatus::Failed: return "failed";
  }
  return "?";
}

std::string window_label(double window_m) { return fmt::format("{}", window_m); }

EvalReport evaluate(const std::string& name, const io::Trajectory& gt, const io::Trajectory& est,
                    const std::vector<double>& windows_m, std::size_t max_pairs) {
  const Aligned aligned = first_pairs(match_and_align(gt, est), max_pairs);
  EvalReport report;
  report.name = name;
  report.num_poses = est.size();
  report.num_matched = aligned.size();
  report.max_abs_dt = aligned.max_abs_dt;
  report.rte = rte(aligned, windows_m);
  report.ate_first = ate_first_pose(aligned);
  report.ate_se3 = ate_se3_aligned(aligned);
  return report;
}

std::string to_table(const std::vector<EvalReport>& reports) {
  if (reports.empty()) return "";
  check_same_windows(reports);
  std::vector<std::string> header = {"estimate", "poses", "matched"};
  for (const RteResult& w : reports.front().rte) {
    const std::string label = window_label(w.window_m);
    header.push_back("RTEt_" + label + "m [m]");
    header.push_back("RTEr_" + label + "m [deg]");
  }
  for (const char* h : {"ATEt [m]", "ATEr [deg]", "ATEt_se3 [m]", "ATEr_se3 [deg]"}) header.emplace_back(h);
  const bool run_info = has_run_info(reports);
  if (run_info) {
    header.emplace_back("Hz");
    header.emplace_back("status");
  }

  std::vector<std::vector<std::string>> rows;
  for (const EvalReport& r : reports) {
    std::vector<std::string> row = {r.name, std::to_string(r.num_poses), std::to_string(r.num_matched)};
    for (const RteResult& w : r.rte) {
      row.push_back(table_number(w.trans_rmse_m));
      row.push_back(table_number(w.rot_rmse_deg));
    }
    for (double v : {r.ate_first.trans_rmse_m, r.ate_first.rot_rmse_deg, r.ate_se3.trans_rmse_m,
                     r.ate_se3.rot_rmse_deg}) {
      row.push_back(table_number(v));
    }
    if (run_info) {
      row.push_back(std::isfinite(r.hz) ? fmt::format("{:.1f}", r.hz) : std::string("-"));
      row.push_back(r.status.empty() ? std::string("-") : r.status);
    }
    rows.push_back(std::move(row));
  }

  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& row : rows) width[c] = std::max(width[c], row[c].size());
  }
  auto format_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c > 0) line += "  ";
      // Names left-aligned, numbers right-aligned.
      line += (c == 0) ? fmt::format("{:<{}}", row[c], width[c]) : fmt::format("{:>{}}", row[c], width[c]);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    return line + "\n";
  };
  std::string out = format_row(header);
  for (const auto& row : rows) out += format_row(row);
  return out;
}

std::string to_csv(const std::vector<EvalReport>& reports) {
  if (reports.empty()) return "";
  check_same_windows(reports);
  std::string out = "name,poses,matched,max_abs_dt";
  for (const RteResult& w : reports.front().rte) {
    const std::string label = window_label(w.window_m);
    out += fmt::format(",RTEt_{0}m,RTEr_{0}m,windows_{0}m", label);
  }
  out += ",ATEt,ATEr,ATEt_se3,ATEr_se3,hz,status\n";
  for (const EvalReport& r : reports) {
    out += fmt::format("{},{},{},{}", csv_field(r.name), r.num_poses, r.num_matched, number(r.max_abs_dt));
    for (const RteResult& w : r.rte) {
      out += fmt::format(",{},{},{}", number(w.trans_rmse_m), number(w.rot_rmse_deg), w.num_windows);
    }
    out += fmt::format(",{},{},{},{},{},{}\n", number(r.ate_first.trans_rmse_m), number(r.ate_first.rot_rmse_deg),
                       number(r.ate_se3.trans_rmse_m), number(r.ate_se3.rot_rmse_deg), number(r.hz),
                       csv_field(r.status));
  }
  return out;
}

std::string to_json(const std::vector<EvalReport>& reports) {
  std::string out = "[";
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const EvalReport& r = reports[i];
    out += i == 0 ? "\n" : ",\n";
    out += fmt::format("  {{\"name\": {}, \"poses\": {}, \"matched\": {}, \"max_abs_dt\": {},\n", json_string(r.name),
                       r.num_poses, r.num_matched, json_number(r.max_abs_dt));
    out += "   \"rte\": [";
    for (std::size_t k = 0; k < r.rte.size(); ++k) {
      const RteResult& w = r.rte[k];
      out += fmt::format("{}{{\"window_m\": {}, \"trans_m\": {}, \"rot_deg\": {}, \"windows\": {}}}",
                         k == 0 ? "" : ", ", json_number(w.window_m), json_number(w.trans_rmse_m),
                         json_number(w.rot_rmse_deg), w.num_windows);
    }
    out += "],\n";
    out += fmt::format("   \"ate\": {{\"trans_m\": {}, \"rot_deg\": {}}},\n", json_number(r.ate_first.trans_rmse_m),
                       json_number(r.ate_first.rot_rmse_deg));
    out += fmt::format("   \"ate_se3\": {{\"trans_m\": {}, \"rot_deg\": {}}},\n", json_number(r.ate_se3.trans_rmse_m),
                       json_number(r.ate_se3.rot_rmse_deg));
    out += fmt::format("   \"hz\": {}, \"status\": {}}}", json_number(r.hz),
                       r.status.empty() ? std::string("null") : json_string(r.status));
  }
  out += reports.empty() ? "]\n" : "\n]\n";
  return out;
}

}  // namespace form::eval
