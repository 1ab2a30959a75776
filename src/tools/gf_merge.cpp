// gf_merge: joins the shards written by gf_precompute --columns A:B into one model file.
#include <cstdio>
#include <string>
#include <vector>

#include "deformable_gf/model/model_checkpoint.h"

int main(int argc, char** argv) {
  if (argc < 3 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr,
                 "usage: gf_merge OUT PART...\n"
                 "  joins partial model files (gf_precompute --columns A:B shards of the same mesh,\n"
                 "  support, material, method and precision, together covering every column once)\n");
    return 2;
  }
  try {
    const std::vector<std::string> parts(argv + 2, argv + argc);
    deformable_gf::merge_models(parts, argv[1]);
    std::printf("wrote %s from %zu parts\n", argv[1], parts.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_merge: error: %s\n", e.what());
    return 1;
  }
}
