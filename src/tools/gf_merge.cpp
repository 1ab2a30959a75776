// gf_merge: joins the shards written by gf_precompute --columns A:B into one model file.
#include <cstdio>
#include <string>
#include <vector>

#include "cli_args.h"
#include "deformable_gf/io/model_checkpoint.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  try {
    const cli::Args a = cli::parse(argc, argv, {"--help"}, {});
    if (a.count("--help") || a.positional.size() < 2) {
      std::fprintf(stderr,
                   "usage: gf_merge OUT PART...\n"
                   "  joins partial model files (gf_precompute --columns A:B shards of the same mesh,\n"
                   "  support, material, method and precision, together covering every column once);\n"
                   "  OUT is written atomically and may replace a complete model, never a part,\n"
                   "  a checkpoint or another file\n");
      return 2;
    }
    const std::string out = a.positional[0];
    const std::vector<std::string> parts(a.positional.begin() + 1, a.positional.end());
    cli::check_output(out, parts, true);
    merge_models(parts, out);
    std::printf("wrote %s from %zu parts\n", out.c_str(), parts.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_merge: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
