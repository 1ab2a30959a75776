// The command-line tools end to end: exit codes and the messages users see.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/model/model_file.h"

using namespace deformable_gf;

namespace {

struct ToolRun {
  int status;
  std::string output;
};

ToolRun run(const std::string& cmd) {
  ToolRun r{0, ""};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  r.status = WEXITSTATUS(pclose(p));
  return r;
}

}  // namespace

TEST(Tools, PrecomputeAndInfoOnAMeshFile) {
  write_mesh("/tmp/dgf_tool_nodule.ply", nodule(2).mesh);
  const ToolRun pre = run(std::string(DGF_GF_PRECOMPUTE) +
                      " --mesh /tmp/dgf_tool_nodule.ply --fix-below 0,0,1,-0.015 --poisson 0.3 "
                      "--output /tmp/dgf_tool_model.h5");
  ASSERT_EQ(pre.status, 0) << pre.output;
  EXPECT_NE(pre.output.find("GF columns ["), std::string::npos) << "no progress bar: " << pre.output;
  EXPECT_NE(pre.output.find("peak memory"), std::string::npos);
  const GFModel m = load_model("/tmp/dgf_tool_model.h5");
  EXPECT_EQ(m.num_vertices(), 66);
  EXPECT_EQ(m.poisson_ratio, 0.3);
  for (int v : m.fixed) EXPECT_LE(m.mesh.vertices(2, v) * m.length_scale_m, -0.015 + 1e-12);
  const ToolRun info = run(std::string(DGF_GF_INFO) + " /tmp/dgf_tool_model.h5");
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("66 ("), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("float32"), std::string::npos);
}

TEST(Tools, BadInputGetsAClearErrorAndNonZeroExit) {
  TriangleMesh open = nodule(1).mesh;
  open.faces.conservativeResize(3, open.faces.cols() - 2);
  write_mesh("/tmp/dgf_tool_open.obj", open);
  ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --mesh /tmp/dgf_tool_open.obj --fix-bottom 0.2 --output /tmp/x.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("open mesh"), std::string::npos) << r.output;

  r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --fix-below 0,0,1,-10 --output /tmp/x.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("selects no vertex"), std::string::npos) << r.output;

  r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --poisson abc --output /tmp/x.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("'abc' is not a number"), std::string::npos) << r.output;

  std::ofstream("/tmp/dgf_tool_junk.h5") << "junk";
  r = run(std::string(DGF_GF_INFO) + " /tmp/dgf_tool_junk.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("not an HDF5 file"), std::string::npos) << r.output;
}
