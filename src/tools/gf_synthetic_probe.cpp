// gf_synthetic_probe: a GF model plays the real object; a simulated robot presses the
// vertices of a probe plan and a simulated camera watches (thesis 6.2 without a robot).
// Writes the probe measurement file gf_estimate reads.
#include <cstdio>
#include <iostream>

#include "cli_args.h"
#include "synthetic_args.h"
#include "deformable_gf/io/model_file.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  try {
    std::vector<std::string> options = cli::synthetic_options();
    options.push_back("--output");
    auto args = cli::parse(argc, argv, {"--help"}, options);
    if (args.count("--help") || argc == 1) {
      std::cout << "usage: gf_synthetic_probe --model FILE --plan FILE --output FILE [options]\n\n"
                << cli::kSyntheticUsage
                << "Output\n  --output FILE         probe measurements (docs/file_format.md \"Probe measurements\")\n";
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    for (const char* k : {"--model", "--plan", "--output"})
      if (!args.count(k)) throw std::invalid_argument(std::string(k) + " FILE is required");
    cli::check_output(args["--output"], {args["--model"], args["--plan"]}, false);
    const GFModel model = load_model(args["--model"]);
    const ProbePlan plan = read_probe_plan(args["--plan"]);
    const SyntheticSession s = simulate_probing(model, plan, cli::synthetic_probing_options(args, model));
    write_probe_measurements(session_measurements(s), args["--output"]);
    size_t seen = 0;
    for (const SyntheticPress& p : s.presses) seen += p.record.displacements.size() + p.record.points_m.cols();
    std::printf("gf_synthetic_probe: %zu presses, %.1f observations per press (%d vertices)\n", s.presses.size(),
                s.presses.empty() ? 0.0 : double(seen) / s.presses.size(), model.num_vertices());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_synthetic_probe: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
