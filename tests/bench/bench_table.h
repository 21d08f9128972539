// BenchTable: the rows `make bench` prints, each figure beside its same-run baseline.
#ifndef YOUBOT_TESTS_BENCH_BENCH_TABLE_H_
#define YOUBOT_TESTS_BENCH_BENCH_TABLE_H_

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace youbot::bench {

struct BenchRow {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string baseline_name;  // empty when the row has no baseline
  double baseline = 0.0;
};

class BenchTable {
 public:
  explicit BenchTable(std::string title) : title_(std::move(title)) {}

  // Adds a figure with no baseline.
  void Add(std::string name, double value, std::string unit) {
    rows_.push_back({std::move(name), value, std::move(unit), "", 0.0});
  }
  // Adds a figure beside a baseline measured in the same run.
  void Add(std::string name, double value, std::string unit, std::string baseline_name,
           double baseline) {
    rows_.push_back({std::move(name), value, std::move(unit), std::move(baseline_name), baseline});
  }

  void Print() const {
    std::printf("\n## %s\n\n", title_.c_str());
    std::printf("| figure | value | unit | baseline (same run) | baseline value | ratio |\n");
    std::printf("|---|---:|---|---|---:|---:|\n");
    for (const BenchRow& row : rows_) {
      if (row.baseline_name.empty()) {
        std::printf("| %s | %.4g | %s | | | |\n", row.name.c_str(), row.value, row.unit.c_str());
      } else {
        const double ratio = row.baseline != 0.0 ? row.value / row.baseline : 0.0;
        std::printf("| %s | %.4g | %s | %s | %.4g | %.3f |\n", row.name.c_str(), row.value,
                    row.unit.c_str(), row.baseline_name.c_str(), row.baseline, ratio);
      }
    }
    std::fflush(stdout);
  }

 private:
  std::string title_;
  std::vector<BenchRow> rows_;
};

// Returns the q-quantile (0..1) of samples; 0 for none.
inline double Quantile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const size_t index = std::min(samples.size() - 1, static_cast<size_t>(q * (samples.size() - 1) + 0.5));
  return samples[index];
}

}  // namespace youbot::bench

#endif  // YOUBOT_TESTS_BENCH_BENCH_TABLE_H_
