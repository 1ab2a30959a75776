// Wavelet-compressed models in the simulation the node runs (Simulation, kept
// compressed: fast summation, thesis 3.3.4) against the dense model they were compressed
// from: resident memory, load time and full-surface deformation rate and error.
//
//   bench_model_memory --dense D.h5 --compressed W.h5 [--compressed W2.h5 ...] [--baseline B.h5]
//                      [--s N] [--indefinite-model refuse|symmetrize] [--quick] [--out DIR]
//
// Memory and load time are measured in fresh child processes, one per model, each
// loading the model into a Simulation as the node does (health check included); the
// baseline (default: the embedded nodule) gives the fixed overhead of a process with a
// tiny model. Deformation: N constrained vertices around the top (s = N, default 100),
// the whole surface evaluated (2.20 dense; fast summation's inverse transform for the
// compressed ones), timed interleaved on every model in this process; the error is each
// compressed model's RMS deformation error relative to the dense model's (eq. 7.1 on
// the displacement field). --indefinite-model is the node's ~indefinite_model for every
// model: `symmetrize` runs a compression that thresholding left indefinite (gf_compress
// --allow-indefinite) from its symmetric part, each contact set certified by Cholesky.
// The summary's headline numbers are the first compressed model's.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>

#include "bench_common.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/multires/wavelet_gf.h"
#include "deformable_gf/simulation/simulation.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

struct LoadRun {
  bool ok;
  double peak_mib, rss_mib, load_s;
};

IndefinitePolicy indefinite = IndefinitePolicy::Refuse;

SimulationConfig config() {
  SimulationConfig c;
  c.max_contact_vertices = 1000000;  // the deformation is measured at the given s, not degraded
  c.indefinite_model = indefinite;
  return c;
}

LoadRun measure_load(const std::string& path) {
  return in_child<LoadRun>([&](LoadRun& r) {
    try {
      Simulation sim(config());
      const auto t0 = Clock::now();
      sim.load_model(path);
      r.load_s = seconds_since(t0);
      r.rss_mib = rss_mib();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_model_memory: %s: %s\n", path.c_str(), e.what());
      _exit(1);
    }
  });
}

double compressed_mib(const GFModel& m) {
  if (!m.wavelet) return 0;
  auto bytes = [](const SparseBlockColumns& c) {
    return c.blocks.size() * sizeof(float) + c.row.size() * sizeof(int32_t) + c.col_ptr.size() * sizeof(int64_t);
  };
  return (bytes(m.wavelet->pp) + bytes(m.wavelet->up)) / (1024.0 * 1024.0);
}

// The s free vertices highest along y (the remeshed bunny's up; any axis would do for
// a timing, y keeps the pressed patch on the bunny's back).
std::vector<int> top_vertices(const GFModel& m, int s) {
  std::vector<int> v = m.free;
  std::sort(v.begin(), v.end(), [&](int a, int b) { return m.mesh.vertices(1, a) > m.mesh.vertices(1, b); });
  v.resize(std::min<size_t>(s, v.size()));
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dense, baseline = DGF_DEFAULT_MODEL;
  std::vector<std::string> compressed;
  int s = 100;
  std::string policy = "refuse";
  const Args args = parse_args(argc, argv,
                               "bench_model_memory --dense D.h5 --compressed W.h5 [--compressed W2.h5 ...] [--baseline B.h5] "
                               "[--s N] [--indefinite-model refuse|symmetrize] [--quick] [--out DIR]",
                               [&](int i) {
                                 const std::string a = argv[i];
                                 if (i + 1 >= argc) return -1;
                                 if (a == "--dense") dense = argv[i + 1];
                                 else if (a == "--compressed") compressed.push_back(argv[i + 1]);
                                 else if (a == "--baseline") baseline = argv[i + 1];
                                 else if (a == "--s") s = std::atoi(argv[i + 1]);
                                 else if (a == "--indefinite-model") policy = argv[i + 1];
                                 else return -1;
                                 return 1;
                               });
  if (dense.empty() || compressed.empty() || s < 1) {
    std::fprintf(stderr, "bench_model_memory: --dense and --compressed are required, --s must be >= 1\n");
    return 2;
  }
  try {
    indefinite = parse_indefinite_policy(policy);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "bench_model_memory: --indefinite-model %s\n", e.what());
    return 2;
  }
  std::printf("%s\n", use_blas_threads(1).c_str());
  // children first, from a process that holds no model (a fork shares the parent's pages)
  const LoadRun base = measure_load(baseline), d = measure_load(dense);
  std::vector<LoadRun> w;
  for (const std::string& c : compressed) w.push_back(measure_load(c));
  if (!base.ok || !d.ok || std::any_of(w.begin(), w.end(), [](const LoadRun& r) { return !r.ok; })) {
    std::fprintf(stderr, "bench_model_memory: loading a model failed (above)\n");
    return 1;
  }
  Simulation sd(config());
  sd.load_model(dense);
  const GFModel& md = sd.model();
  std::vector<std::unique_ptr<Simulation>> sw;
  for (const std::string& c : compressed) {
    sw.push_back(std::make_unique<Simulation>(config()));
    sw.back()->load_model(c);
    const GFModel& mw = sw.back()->model();
    if (md.num_vertices() != mw.num_vertices() || md.free != mw.free)
      throw std::invalid_argument(c + " is not of the dense model's mesh and support");
    if (!mw.wavelet) throw std::invalid_argument(c + " has no wavelet GFs (gf_compress makes them)");
  }

  const std::vector<int> S = top_vertices(md, s);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, S.size());
  u.row(1).setConstant(-0.01 * sd.object_extent_m().maxCoeff());
  sd.set_prescribed_contacts(S, u);
  for (auto& x : sw) x->set_prescribed_contacts(S, u);
  const int reps = args.quick ? 5 : 40;
  std::vector<double> td;
  std::vector<std::vector<double>> tw(sw.size());
  Eigen::Matrix3Xd ud;
  std::vector<Eigen::Matrix3Xd> uw(sw.size());
  for (int k = 0; k < reps; ++k) {  // interleaved: all see the same machine state
    // a new press depth every repetition: every constrained column's load changes, so
    // the incremental deformation (2.21) recomputes the whole sum instead of copying it
    const Eigen::Matrix3Xd uk = (1.0 + 0.01 * ((k + 1) % 2)) * u;
    sd.set_prescribed_contacts(S, uk);
    for (auto& x : sw) x->set_prescribed_contacts(S, uk);
    td.push_back(time_seconds([&] { ud = sd.deformation(); }));
    for (size_t i = 0; i < sw.size(); ++i) tw[i].push_back(time_seconds([&] { uw[i] = sw[i]->deformation(); }));
  }
  const Stats sdn = stats(td);
  const double overhead = base.rss_mib, net_d = d.rss_mib - overhead;
  std::printf("model            %d vertices (%zu free), s = %zu constrained vertices, ~indefinite_model %s\n",
              md.num_vertices(), md.free.size(), S.size(), policy.c_str());
  std::printf("%-12s %12s %12s %12s %12s\n", "", "RSS [MiB]", "peak [MiB]", "net [MiB]", "load [s]");
  std::printf("%-12s %12.1f %12.1f %12s %12.3f\n", "baseline", base.rss_mib, base.peak_mib, "-", base.load_s);
  std::printf("%-12s %12.1f %12.1f %12.1f %12.3f\n", "dense", d.rss_mib, d.peak_mib, net_d, d.load_s);
  for (size_t i = 0; i < sw.size(); ++i)
    std::printf("compressed %zu %12.1f %12.1f %12.1f %12.3f\n", i + 1, w[i].rss_mib, w[i].peak_mib,
                w[i].rss_mib - overhead, w[i].load_s);
  std::printf("dense            deformation median %.3g ms\n", 1e3 * sdn.median);
  Csv csv(args, "model_memory", {"model", "rss_mib", "peak_mib", "net_mib", "load_s", "deformation_median_s", "rms_error"});
  csv.row({"baseline", num(base.rss_mib), num(base.peak_mib), "0", num(base.load_s), "", ""});
  csv.row({"dense", num(d.rss_mib), num(d.peak_mib), num(net_d), num(d.load_s), num(sdn.median), "0"});
  Summary sum(args, "bench_model_memory");
  for (size_t i = 0; i < sw.size(); ++i) {
    const GFModel& mw = sw[i]->model();
    const double wav_mib = compressed_mib(mw);
    const double file_mib = std::filesystem::file_size(compressed[i]) / (1024.0 * 1024.0);
    const double net_w = w[i].rss_mib - overhead;
    const double rms = (uw[i] - ud).norm() / ud.norm();
    const Stats swn = stats(tw[i]);
    const std::string name = std::filesystem::path(compressed[i]).stem().string();
    std::printf("compressed %zu     %s: %s\n", i + 1, name.c_str(),
                mw.render_symmetric_part ? "indefinite, rendered from its symmetric part (each contact set certified by Cholesky)"
                                         : "definite, rendered as stored");
    if (mw.render_symmetric_part)
      std::printf("  softening      own compliances raised by %.4g of themselves for this contact set (%ld raises)\n",
                  sw[i]->solver().definiteness_softening(), sw[i]->solver().softening_raises());
    std::printf("  GFs            %.1f MiB in memory (wavelet blocks), file %.1f MiB; net RSS / GF size = %.2f (goal <= 1.5)\n",
                wav_mib, file_mib, net_w / wav_mib);
    std::printf("  load time      compressed / dense = %.2f (goal <= 1)\n", w[i].load_s / d.load_s);
    std::printf("  deformation    median %.3g ms (%.0f Hz, goal >= 1000), RMS error %.2f%% (goal <= 5%%)\n",
                1e3 * swn.median, 1.0 / swn.median, 100 * rms);
    csv.row({name, num(w[i].rss_mib), num(w[i].peak_mib), num(net_w), num(w[i].load_s), num(swn.median), num(rms)});
    if (i) continue;  // the headline numbers are the first compressed model's
    sum.set("compressed_net_rss_over_gf_size", net_w / wav_mib,
            "resident memory of a Simulation holding the compressed 10k model, less a nodule process's, over its wavelet GF size (goal <= 1.5)");
    sum.set("compressed_fixed_overhead_mib", overhead, "resident memory of a Simulation process holding the 258-vertex nodule");
    sum.set("compressed_over_dense_load_time", w[i].load_s / d.load_s,
            "load time of the compressed over the dense 10k model, health check included (goal <= 1)");
    sum.set("compressed_deformation_hz", 1.0 / swn.median,
            "full-surface deformation of the compressed 10k model at s constrained vertices, per second (goal >= 1000)");
    sum.set("compressed_deformation_rms", rms, "RMS deformation error of the compressed against the dense model (goal <= 0.05)");
  }
  sum.write();
  return 0;
}
