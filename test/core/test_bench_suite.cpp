// The benchmark suite's quick mode (docs/benchmarks.md): scripts/run_benchmarks.sh --quick runs every
// bench of bench/suite.list with --quick and writes the report, so a broken benchmark,
// plot or results script fails CI. Each bench checks its own bounds (stability: drift,
// NaN, errors against direct solves; the singular capacitance refused with state kept)
// and exits non-zero when one breaks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The CSV column `col` of the first row whose first cell is `key`.
std::string csv_cell(const std::string& text, const std::string& key, const std::string& col) {
  std::istringstream in(text);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  const auto it = std::find(names.begin(), names.end(), col);
  if (it == names.end()) return "";
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream r(line); std::getline(r, header, ',');) cells.push_back(header);
    if (!cells.empty() && cells[0] == key && cells.size() == names.size()) return cells[it - names.begin()];
  }
  return "";
}

// The largest value of column `col` over the rows whose first cell is `key` (-1: none).
double csv_max(const std::string& text, const std::string& key, const std::string& col) {
  double worst = -1;
  std::istringstream in(text);
  std::string line, rest;
  std::getline(in, line);
  const std::string header = line;
  while (std::getline(in, line)) {
    const std::string v = csv_cell(header + "\n" + line, key, col);
    if (!v.empty()) worst = std::max(worst, std::stod(v));
  }
  return worst;
}

}  // namespace

TEST(Tools, BenchmarkSuiteQuickMode) {
  char tmpl[] = "/tmp/dgf_bench_quick_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string out = tmpl;
  const std::string cmd = std::string("bash ") + DGF_RUN_BENCHMARKS + " --quick --bin " + DGF_BENCH_DIR + " --out " +
                          out + " > " + out + "/run.log 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string log = slurp(out + "/run.log");
  ASSERT_EQ(status, 0) << log;
  // every bench of the list ran and succeeded; the report, the plots and RESULTS.md exist
  const std::string runs = slurp(out + "/raw/runs.csv");
  for (const char* b : {"bench_stability", "bench_haptic_latency", "bench_scaling", "bench_skip", "bench_fem_baseline"}) {
    EXPECT_EQ(csv_cell(runs, b, "status"), "0") << b << "\n" << runs;
    EXPECT_FALSE(slurp(out + "/" + b + ".md").empty()) << b;
  }
  for (const char* png : {"stability_rss.png", "stability_drift.png", "haptic_latency_hist.png", "scaling_precompute.png",
                          "scaling_summation.png", "scaling_capacitance.png", "fem_baseline.png", "skip.png"}) {
    std::ifstream f(out + "/" + png, std::ios::binary);
    char sig[8] = {};
    f.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG") << png;
  }
  const std::string results = slurp(out + "/RESULTS.md");
  EXPECT_NE(results.find("scripts/run_benchmarks.sh"), std::string::npos) << results;
  EXPECT_NE(results.find("Table 7.1"), std::string::npos) << results;
  // numbers in RESULTS.md come from this run's CSV: the speed-up against the fair FEM baseline
  const std::string speedup = csv_cell(slurp(out + "/raw/fem_baseline.csv"), "nodule L3", "speedup_fair");
  ASSERT_FALSE(speedup.empty());
  EXPECT_GT(std::stod(speedup), 1.0);
  // summary.json merges the benches' headline numbers (positive numbers here) with the command
  const std::string summary = slurp(out + "/summary.json");
  EXPECT_NE(summary.find("\"command\": \"scripts/run_benchmarks.sh --quick"), std::string::npos) << summary;
  for (const std::string key : {"haptic_step_p99_us", "fair_fem_speedup_min"}) {
    const size_t at = summary.find("\"" + key + "\": ");
    ASSERT_NE(at, std::string::npos) << key << "\n" << summary;
    EXPECT_GT(std::atof(summary.c_str() + at + key.size() + 4), 0.0) << key << "\n" << summary;
    EXPECT_NE(summary.find("\"" + key + "_note\": "), std::string::npos) << key;
  }
  // the stability bounds, read back from the CSV (independent of the bench's own check)
  const std::string walk = slurp(out + "/raw/stability_walk.csv");
  for (const char* path : {"float64", "float32"}) {
    EXPECT_GE(csv_max(walk, path, "max_residual"), 0) << walk;
    EXPECT_LT(csv_max(walk, path, "max_residual"), 1e-9) << path;
    EXPECT_LT(csv_max(walk, path, "err_vs_fresh"), 1e-9) << path;
  }
  EXPECT_LT(csv_max(walk, "float64", "err_u_vs_direct"), 1e-8);
  EXPECT_LT(csv_max(walk, "float32", "err_u_vs_direct"), 1e-5);
  EXPECT_LT(csv_max(walk, "float32", "err_force_vs_direct"), 1e-5);
  // a bench that fails makes the command fail, naming it
  const std::string bad = std::string("bash ") + DGF_RUN_BENCHMARKS + " --quick --bin /nonexistent --out " + out +
                          "/bad > " + out + "/bad.log 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_NE(slurp(out + "/bad.log").find("bench_stability"), std::string::npos) << slurp(out + "/bad.log");
  std::system(("rm -rf " + out).c_str());
}
