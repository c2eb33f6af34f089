#include "form_io/file_sequence_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "form/error.hpp"
#include "form_io/organize.hpp"

namespace form::io {
namespace {

// Median spacing of the stamps, as a rate; 0 when unknown.
double rate_from_stamps(const std::vector<double>& stamps) {
  std::vector<double> d;
  for (size_t i = 1; i < stamps.size(); ++i) {
    if (stamps[i] > stamps[i - 1]) d.push_back(stamps[i] - stamps[i - 1]);
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return 1.0 / d[d.size() / 2];
}

class FileSequenceSource : public ScanSource {
 public:
  FileSequenceSource(FileSequence sequence, const SourceOptions& options) : seq_(std::move(sequence)) {
    if (seq_.files.empty()) throw form::Error(seq_.root + ": no scan files found");
    if (!seq_.stamps.empty() && seq_.stamps.size() != seq_.files.size()) {
      throw form::Error(seq_.root + ": times file has " + std::to_string(seq_.stamps.size()) + " stamps for " +
                        std::to_string(seq_.files.size()) + " scans");
    }
    if (seq_.poses.size() > seq_.files.size()) {
      throw form::Error(seq_.root + ": poses file has " + std::to_string(seq_.poses.size()) + " poses for " +
                        std::to_string(seq_.files.size()) + " scans");
    }
    rate_given_ = options.rate_hz > 0;
    rate_ = options.rate_hz > 0 ? options.rate_hz : rate_from_stamps(seq_.stamps);
    if (!(rate_ > 0)) rate_ = 10.0;
    organize_ = organize_options(options, rate_);
    if (organize_.rows <= 0) organize_.rows = scanlines_from_sample();
    try {
      first_ = read(0);  // fails early on an unreadable first file
    } catch (const EmptyScan&) {
      // Readable but empty: next() reads it again and reports it, so the caller can skip it.
    }
  }

  std::optional<Frame> next() override {
    if (next_ >= seq_.files.size()) return std::nullopt;
    if (next_ == 0 && first_) {
      ++next_;
      Frame f = std::move(*first_);
      first_.reset();
      return f;
    }
    return read(next_++);
  }

  std::string description() const override {
    std::string s = seq_.kind + " " + seq_.root + " (" + std::to_string(seq_.files.size()) + " scans";
    if (first_) s += ", " + std::to_string(first_->scan.rows) + " x " + std::to_string(first_->scan.cols);
    if (!seq_.stamps.empty()) {
      s += ", stamps from times.txt";
    } else if (!stamps_from_points_) {
      // Nothing says when the scans were taken: say what is assumed, and how to change it.
      s += fmt_rate(rate_) + (rate_given_ ? " (--rate)" : " assumed (no times.txt; --rate sets it)");
    }
    if (!seq_.poses.empty()) s += ", " + std::to_string(seq_.poses.size()) + " reference poses";
    return s + ")";
  }

  std::optional<size_t> size_hint() const override { return seq_.files.size(); }

  std::optional<std::vector<std::pair<double, form::Pose>>> ground_truth() const override {
    if (seq_.poses.empty()) return std::nullopt;
    std::vector<std::pair<double, form::Pose>> gt;
    for (size_t i = 0; i < seq_.poses.size(); ++i) {
      gt.emplace_back(seq_.stamps.empty() ? static_cast<double>(i) / rate_ : seq_.stamps[i], seq_.poses[i]);
    }
    return gt;
  }

 private:
  Frame read(size_t i) {
    RawCloud cloud = seq_.read(seq_.files[i]);
    const bool absolute_times = !cloud.time.empty() && std::isfinite(cloud.time.front()) && cloud.time.front() > 1e5;
    stamps_from_points_ = stamps_from_points_ || (seq_.stamps.empty() && absolute_times);
    if (!seq_.stamps.empty()) cloud.stamp = seq_.stamps[i];
    else if (!absolute_times) cloud.stamp = static_cast<double>(i) / rate_;
    const bool unorganized = cloud.cols <= 0 && cloud.column.empty();
    Frame frame = make_frame(std::move(cloud), organize_, static_cast<int>(i));
    // Columns inferred from the first scan read hold for the sequence: one grid for all.
    if (unorganized && organize_.cols <= 0) organize_.cols = frame.scan.cols;
    return frame;
  }

  // Without rings, an organized layout or a beam table, the scanlines are recovered from each
  // cloud, and a top beam that saw only sky that sweep is missing: its scan would have one row
  // less than the others and be skipped. The most scanlines found in up to 8 files spread
  // over the sequence, rounded up to a sensor's beam count (likely_beam_count), fix the row
  // count; missing ones then become empty rows. 0 when the files carry their rows (or none
  // could be read: read() reports it).
  int scanlines_from_sample() {
    const size_t n = seq_.files.size(), samples = std::min<size_t>(8, n);
    int rows = 0;
    for (size_t k = 0; k < samples; ++k) {
      const size_t i = samples == 1 ? 0 : k * (n - 1) / (samples - 1);
      try {
        const int found = recovered_scanlines(seq_.read(seq_.files[i]), organize_);
        if (found < 0) return 0;  // the files carry their rows
        rows = std::max(rows, found);
      } catch (const form::Error&) {
        // An unreadable or bad file is reported when the run reaches it.
      }
    }
    return likely_beam_count(rows);
  }

  // ", stamps every 0.1 s (10 Hz)"
  static std::string fmt_rate(double rate) {
    char text[64];
    std::snprintf(text, sizeof(text), ", stamps every %.4g s (%.4g Hz)", 1.0 / rate, rate);
    return text;
  }

  FileSequence seq_;
  bool rate_given_ = false;
  bool stamps_from_points_ = false;  // absolute point times gave the stamps
  double rate_ = 10.0;
  OrganizeOptions organize_;
  std::optional<Frame> first_;
  size_t next_ = 0;
};

}  // namespace

std::unique_ptr<ScanSource> make_file_sequence_source(FileSequence sequence, const SourceOptions& options) {
  return std::make_unique<FileSequenceSource>(std::move(sequence), options);
}

}  // namespace form::io
