// gf_precompute does its cheap checks before its expensive work: a missing output folder
// and a stale partial output of another problem are refused before the input checks,
// meshing and factorisation; --quiet drops only the progress output, not the summary.
#include <gtest/gtest.h>

#include <filesystem>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/off_file.h"
#include "tool_run.h"

using namespace deformable_gf;
namespace fs = std::filesystem;
using test::run;
using test::ToolRun;

TEST(PrecomputeEarlyChecks, AMissingOutputFolderIsRefusedBeforeAnyWork) {
  const ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) +
                        " --builtin nodule --levels 1 --quiet --output /tmp/dgf_no_such_folder/sub/m.h5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("/tmp/dgf_no_such_folder/sub) does not exist"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists("/tmp/dgf_no_such_folder"));
}

TEST(PrecomputeEarlyChecks, AStalePartialIsRefusedBeforeTheInputChecks) {
  const std::string d = "/tmp/dgf_early_partial";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string out = d + "/m.h5";
  // a shard of one problem leaves a partial file at the output
  const ToolRun shard = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --quiet --shard 0/2 --output " + out);
  ASSERT_EQ(shard.status, 0) << shard.output;
  // another problem whose input check (an inverted surface, found by the precompute) would fail:
  // the partial is named first, so it was looked at before the precompute started
  TriangleMesh inverted = nodule(1).mesh;
  inverted.faces.row(1).swap(inverted.faces.row(2));
  write_off(d + "/inverted.off", inverted);
  const ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --mesh " + d + "/inverted.off --fix-bottom 0.2 --quiet --output " + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("is a partial model of another problem (different mesh hash"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("inverted"), std::string::npos) << r.output;
  // the same problem resumes it
  const ToolRun same = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --quiet --shard 0/2 --output " + out);
  EXPECT_EQ(same.status, 0) << same.output;
  fs::remove_all(d);
}

TEST(PrecomputeEarlyChecks, QuietKeepsTheSummary) {
  const std::string out = "/tmp/dgf_early_quiet.h5";
  fs::remove(out);
  const ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --quiet --output " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + out + " (fem)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("GF columns ["), std::string::npos) << r.output;  // no progress bar
  fs::remove(out);
}
