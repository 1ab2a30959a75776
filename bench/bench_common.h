// Shared helpers of the benchmark suite (scripts/run_benchmarks.sh): command-line
// options every suite bench takes (--quick, --out DIR), order statistics of timings,
// CSV output and headline numbers (summary_<bench>.json) that scripts/bench_report.py
// reads, the BLAS thread count, and the process's resident memory.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "deformable_gf/capacitance/blas_threads.h"

namespace deformable_gf::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

inline double time_seconds(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return seconds_since(t0);
}

/// Options of a suite bench: --quick (short run for CI), --out DIR (CSV files; none
/// without it), plus bench-specific ones handled by `extra` (returns the number of extra
/// arguments it consumed, or -1 if it does not know the option).
struct Args {
  bool quick = false;
  std::string out;
};

inline Args parse_args(int argc, char** argv, const char* usage,
                       const std::function<int(int i)>& extra = nullptr) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      a.quick = true;
    } else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      a.out = argv[++i];
    } else {
      const int used = extra ? extra(i) : -1;
      if (used < 0) {
        std::fprintf(stderr, "unknown option '%s'\nusage: %s\n", argv[i], usage);
        std::exit(2);
      }
      i += used;
    }
  }
  return a;
}

/// Order statistics of a sample (any unit).
struct Stats {
  double median = NAN, p25 = NAN, p75 = NAN, p99 = NAN, p999 = NAN, max = NAN, min = NAN;
  size_t count = 0;
};

inline Stats stats(std::vector<double> t) {
  Stats s;
  s.count = t.size();
  if (t.empty()) return s;
  std::sort(t.begin(), t.end());
  auto q = [&](double p) { return t[static_cast<size_t>(p * (t.size() - 1) + 0.5)]; };
  s.median = q(0.5);
  s.p25 = q(0.25);
  s.p75 = q(0.75);
  s.p99 = q(0.99);
  s.p999 = q(0.999);
  s.max = t.back();
  s.min = t.front();
  return s;
}

/// "median [p25, p75]" of `s` times `scale`.
inline std::string fmt(const Stats& s, double scale = 1, const char* f = "%.3g") {
  char b[128], spec[64];
  std::snprintf(spec, sizeof spec, "%s [%s, %s]", f, f, f);
  std::snprintf(b, sizeof b, spec, s.median * scale, s.p25 * scale, s.p75 * scale);
  return b;
}

/// One CSV file DIR/NAME.csv: a header row, then rows of cells (strings or numbers).
/// Without --out nothing is written.
class Csv {
 public:
  Csv(const Args& args, const std::string& name, const std::vector<std::string>& header)
      : path_(args.out.empty() ? "" : args.out + "/" + name + ".csv"), cols_(header.size()) {
    if (path_.empty()) return;
    out_.open(path_);
    if (!out_) throw std::runtime_error("cannot write " + path_ + " (does --out name an existing folder?)");
    row(header);
  }
  void row(const std::vector<std::string>& cells) {
    if (cells.size() != cols_) throw std::logic_error("CSV row of " + path_ + " has the wrong number of cells");
    if (path_.empty()) return;
    for (size_t i = 0; i < cells.size(); ++i) out_ << (i ? "," : "") << cells[i];
    out_ << "\n";
    out_.flush();
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
  size_t cols_;
};

inline std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
inline std::string num(long v) { return std::to_string(v); }
inline std::string num(int v) { return std::to_string(v); }
inline std::string num(size_t v) { return std::to_string(v); }

/// Headline numbers of a bench for docs/benchmarks/summary.json: DIR/summary_NAME.json, a
/// flat JSON object of key -> number (null for a non-finite one) plus key + "_note" ->
/// string; scripts/bench_report.py merges every bench's file. Without --out nothing is
/// written.
class Summary {
 public:
  Summary(const Args& args, const std::string& bench)
      : path_(args.out.empty() ? "" : args.out + "/summary_" + bench + ".json") {}
  void set(const std::string& key, double value, const std::string& note) {
    values_[key] = value;
    notes_[key] = note;
  }
  /// Writes the file (once every key is set); throws if it cannot.
  void write() const {
    if (path_.empty()) return;
    std::ofstream f(path_);
    if (!f) throw std::runtime_error("cannot write " + path_);
    const char* sep = "{\n";
    for (const auto& [k, v] : values_) {
      char b[48];
      std::snprintf(b, sizeof b, "%.6g", v);
      f << sep << "  \"" << k << "\": " << (std::isfinite(v) ? b : "null") << ",\n  \"" << k << "_note\": \""
        << escaped(notes_.at(k)) << "\"";
      sep = ",\n";
    }
    f << (values_.empty() ? "{}\n" : "\n}\n");
    if (!f) throw std::runtime_error("cannot write " + path_);
  }

 private:
  static std::string escaped(const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '"' || c == '\\') o += '\\';
      o += c == '\n' ? ' ' : c;
    }
    return o;
  }
  std::string path_;
  std::map<std::string, double> values_;
  std::map<std::string, std::string> notes_;
};

/// Sets the BLAS/LAPACK thread count as the real-time paths do (capacitance/blas_threads.h)
/// and returns what was done, for the bench's header.
inline std::string use_blas_threads(int n) {
  const int now = deformable_gf::set_blas_threads(n);
  if (now < 0) return "BLAS is not OpenBLAS (no thread control): its default threading";
  return "OpenBLAS threads: " + std::to_string(now) + " (set_blas_threads)";
}

/// Current resident set size [MiB] from /proc/self/statm.
inline double rss_mib() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// Runs `work` in a forked child that fills a trivially copyable T and sends it back
/// through a pipe; returns it with the child's peak RSS [MiB] (from wait4), or ok =
/// false if the child failed. T needs members `bool ok` and `double peak_mib`.
template <class T>
T in_child(const std::function<void(T&)>& work) {
  T r{};
  int fd[2];
  if (pipe(fd) != 0) return r;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    T c{};
    work(c);
    if (write(fd[1], &c, sizeof c) != static_cast<ssize_t>(sizeof c)) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  const ssize_t n = read(fd[0], &r, sizeof r);
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.ok = n == static_cast<ssize_t>(sizeof r) && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  r.peak_mib = ru.ru_maxrss / 1024.0;
  return r;
}

}  // namespace deformable_gf::bench
