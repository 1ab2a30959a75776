// The tools never lose or misread data: no input or model overwritten, root attributes
// under checksum, atomic writes on a full disk, strict constraint files and options.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/io/model_file.h"
#include "fixtures.h"
#include "load_error.h"
#include "tool_run.h"

using namespace deformable_gf;
namespace fs = std::filesystem;

namespace {

using test::load_error;
using test::run;
using test::ToolRun;

// A fresh, empty folder per test: leftovers (temporaries) are seen by listing it.
std::string fresh_dir(const std::string& name) {
  const std::string d = "/tmp/dgf_safety_" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const GFModel& small_model() { return *test::nodule_fixture(2, GFPrecision::Float32).model; }

// A constraint file that the small model solves.
std::string constraints(const std::string& dir, const std::string& body = "") {
  const GFModel& m = small_model();
  std::ostringstream s;
  s << "shear_modulus: 1.0e4\ndisplacements:\n  - {vertex: " << m.free[0] << ", u: [0, 0, -0.001]}\n" << body;
  const std::string path = dir + "/c.yaml";
  std::ofstream(path) << s.str();
  return path;
}

// Runs `cmd` with writes limited to `kib` KiB, SIGXFSZ ignored: writes past it fail with
// EFBIG as on a full disk.
ToolRun run_on_full_disk(const std::string& cmd, int kib) {
  return run("trap '' XFSZ; ulimit -f " + std::to_string(2 * kib) + "; exec " + cmd);
}

}  // namespace

TEST(ToolSafety, GfSolveRefusesToOverwriteItsModelOrAnyModel) {
  const std::string d = fresh_dir("own_model");
  const std::string model = d + "/m.h5", other = d + "/other.h5";
  save_model(small_model(), model);
  save_model(small_model(), other);
  const std::string c = constraints(d);
  const std::string before = slurp(model);
  // the same file by another spelling: compared by identity, not by name
  for (const std::string& out : {model, d + "/./m.h5"}) {
    const ToolRun r = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + c + " --output " + out);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("it is the input '" + model + "'"), std::string::npos) << r.output;
  }
  EXPECT_EQ(slurp(model), before);
  EXPECT_EQ(load_error(model), "");
  const ToolRun over_c = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + c + " --output " + c);
  EXPECT_EQ(over_c.status, 1) << over_c.output;
  // a solution never replaces a model it was not given
  const ToolRun r = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + c + " --output " + other);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("is a GF model file; refusing to write over it"), std::string::npos) << r.output;
  EXPECT_EQ(load_error(other), "");
  // gf_compress and gf_merge: their input is never their output either
  const ToolRun comp = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 " + model + " " + model);
  EXPECT_EQ(comp.status, 1) << comp.output;
  EXPECT_NE(comp.output.find("it is the input"), std::string::npos) << comp.output;
  const ToolRun merge = run(std::string(DGF_GF_MERGE) + " " + model + " " + model);
  EXPECT_EQ(merge.status, 1) << merge.output;
  EXPECT_NE(merge.output.find("it is the input"), std::string::npos) << merge.output;
  EXPECT_EQ(slurp(model), before);
  // a model tool does not replace a file that is not a model
  std::ofstream(d + "/notes.txt") << "keep me\n";
  const ToolRun notes = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 " + model + " " + d + "/notes.txt");
  EXPECT_EQ(notes.status, 1) << notes.output;
  EXPECT_EQ(slurp(d + "/notes.txt"), "keep me\n");
  fs::remove_all(d);
}

// Flips one byte of the 8 bytes of `value` in the file (which must occur there once).
void flip_double_in_file(const std::string& path, double value) {
  std::string bytes = slurp(path);
  char pattern[8];
  std::memcpy(pattern, &value, 8);
  const std::string p(pattern, 8);
  const size_t at = bytes.find(p);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(bytes.find(p, at + 1), std::string::npos) << "the value occurs more than once";
  bytes[at + 6] ^= 0x10;  // the lowest exponent bit: the value halves or doubles
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(ToolSafety, FlippedRootAttributeIsDetectedByLoadModelAndGfInfo) {
  const std::string d = fresh_dir("root_attr");
  GFModel m = small_model();
  // values that occur nowhere else in the file, so that the flip hits the attribute
  m.length_scale_m = 0.0512345678901;
  m.poisson_ratio = 0.4012345678901;
  for (double value : {m.length_scale_m, m.poisson_ratio}) {
    const std::string path = d + "/m.h5";
    save_model(m, path);
    ASSERT_EQ(load_error(path), "");
    flip_double_in_file(path, value);
    const std::string err = load_error(path);
    EXPECT_NE(err.find("checksum mismatch in the root attributes"), std::string::npos) << value << ": " << err;
    const ToolRun info = run(std::string(DGF_GF_INFO) + " " + path);
    EXPECT_EQ(info.status, 1) << info.output;
    EXPECT_EQ(info.output.find("valid: checksums"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("checksum mismatch in the root attributes"), std::string::npos) << info.output;
  }
  fs::remove_all(d);
}

TEST(ToolSafety, RootChecksumCoversTheOptionalDatasetsAndOldVersionsStillRead) {
  const std::string d = fresh_dir("root_old");
  const std::string path = d + "/m.h5";
  save_model(small_model(), path);
  ASSERT_TRUE(small_model().has_gravity());
  {  // dropping the body-force response changes what the file says: detected
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/gf/gravity_pp", H5P_DEFAULT), 0);
    ASSERT_GE(H5Ldelete(f, "/gf/gravity_up", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  EXPECT_NE(load_error(path).find("checksum mismatch in the root attributes"), std::string::npos) << load_error(path);
  save_model(small_model(), path);
  {  // the same file as version 3 wrote it: read with version 3's verification
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Adelete(f, "root_crc32");
    H5Adelete(f, "gf_columns");
    hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    const int32_t v = 3;
    H5Awrite(a, H5T_NATIVE_INT32, &v);
    H5Aclose(a);
    H5Fclose(f);
  }
  EXPECT_EQ(load_error(path), "");
  EXPECT_EQ(load_model(path).provenance.format_version, 3);
  fs::remove_all(d);
}

TEST(ToolSafety, FailedWritesLeaveNoPartialOrTemporaryFileAndFail) {
  const std::string d = fresh_dir("full_disk");
  const std::string model = d + "/m.h5";
  save_model(small_model(), model);
  const std::string c = constraints(d);
  const std::string solve = std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + c + " --output ";
  // shards for gf_merge
  for (const char* k : {"0", "1"}) {
    const ToolRun s = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --quiet --shard " + k +
                          "/2 --output " + d + "/s" + k + ".h5");
    ASSERT_EQ(s.status, 0) << s.output;
  }
  write_off(d + "/in.off", nodule(2).mesh);
  const std::vector<std::string> inputs = entries(d);
  struct Case {
    std::string cmd, target;
  };
  const std::vector<Case> cases = {
      {solve + d + "/out.h5", d + "/out.h5"},
      {solve + d + "/out.csv", d + "/out.csv"},
      {std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 " + model + " " + d + "/out.h5", d + "/out.h5"},
      {std::string(DGF_GF_MERGE) + " " + d + "/out.h5 " + d + "/s0.h5 " + d + "/s1.h5", d + "/out.h5"},
      {std::string(DGF_GF_REMESH) + " " + d + "/in.off " + d + "/out.off --base-faces 32 --levels 2 "
           "--allow-self-intersections --max-hausdorff 1", d + "/out.off"}};  // a coarse fit, past the gate
  for (const Case& k : cases) {
    const ToolRun ok = run(k.cmd);  // the tool works without the limit
    ASSERT_EQ(ok.status, 0) << k.cmd << "\n" << ok.output;
    ASSERT_GT(fs::file_size(k.target), 4096u) << k.cmd;
    // fails without the old file: none afterwards; with it: untouched
    for (bool keep_old : {false, true}) {
      if (!keep_old) fs::remove(k.target);
      else std::ofstream(k.target) << "old content\n";
      const ToolRun r = run_on_full_disk(k.cmd, 4);
      EXPECT_EQ(r.status, 1) << k.cmd << "\n" << r.output;
      EXPECT_EQ(r.output.find("wrote"), std::string::npos) << k.cmd << "\n" << r.output;
      std::vector<std::string> want = inputs;
      if (keep_old) {
        want.push_back(fs::path(k.target).filename().string());
        std::sort(want.begin(), want.end());
        EXPECT_EQ(slurp(k.target), "old content\n") << k.cmd;
      }
      EXPECT_EQ(entries(d), want) << k.cmd << "\n" << r.output;
    }
    fs::remove(k.target);
  }
  fs::remove_all(d);
}

TEST(ToolSafety, ConstraintFileDuplicateAndUnknownKeysAreRefusedByName) {
  const std::string d = fresh_dir("constraints");
  const std::string model = d + "/m.h5", out = d + "/out.csv";
  save_model(small_model(), model);
  const int v = small_model().free[1];
  const std::string id = std::to_string(v);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"displacements:\n  - {vertex: " + id + ", u: [0, 0, 0.001]}\n", "key 'displacements' is given twice"},
      {"tractions:\n  - {vertex: " + id + ", p: [0, 0, 1], normal_only: true}\n",
       "tractions[0]: unknown key 'normal_only'"},
      {"point_loads:\n  - {triangle: 0, barycentric: [1, 0, 0], force: [0, 0, 1], force: [0, 0, 2]}\n",
       "point_loads[0]: key 'force' is given twice"},
  };
  for (const auto& [body, message] : bad) {
    const ToolRun r = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + constraints(d, body) +
                          " --output " + out);
    EXPECT_EQ(r.status, 1) << body << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << body << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  // a traction value inside a displacement entry
  std::ofstream(d + "/p.yaml") << "shear_modulus: 1e4\ndisplacements:\n  - {vertex: " << small_model().free[0]
                               << ", u: [0, 0, -0.001], p: [0, 0, 5]}\n";
  ToolRun r = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + d + "/p.yaml --output " + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("displacements[0]: unknown key 'p'"), std::string::npos) << r.output;
  // an unknown option is refused, not ignored
  r = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + constraints(d) + " --output " + out +
          " --shear-modulus 5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("unknown option --shear-modulus"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // results that overflow: refused, nothing written
  for (const auto& [G, u] : {std::pair<const char*, const char*>{"1e308", "1e300"}, {"1e4", "1e308"}}) {
    std::ofstream(d + "/huge.yaml") << "shear_modulus: " << G << "\ndisplacements:\n  - {vertex: "
                                    << small_model().free[0] << ", u: [0, 0, " << u << "]}\n";
    r = run(std::string(DGF_GF_SOLVE) + " --model " + model + " --constraints " + d + "/huge.yaml --output " + out);
    EXPECT_EQ(r.status, 1) << G << " " << u << ": " << r.output;
    EXPECT_NE(r.output.find("are not finite"), std::string::npos) << G << " " << u << ": " << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(d);
}

TEST(ToolSafety, GfRemeshHonoursOnlyOffAndNeverWritesOverAModel) {
  const std::string d = fresh_dir("remesh");
  write_off(d + "/in.off", nodule(2).mesh);
  save_model(small_model(), d + "/m.h5");
  const std::string model_bytes = slurp(d + "/m.h5");
  const std::string remesh = std::string(DGF_GF_REMESH) + " " + d + "/in.off ";
  for (const std::string out : {"out.stl", "m.h5"}) {
    const ToolRun r = run(remesh + d + "/" + out + " --base-faces 32 --levels 1");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("supported: .off"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(d + "/out.stl"));
  EXPECT_EQ(slurp(d + "/m.h5"), model_bytes);
  // the report is no mesh, but it never goes over a model or the input either
  ToolRun r = run(remesh + d + "/out.off --base-faces 32 --levels 1 --report " + d + "/m.h5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("is a GF model file"), std::string::npos) << r.output;
  r = run(remesh + d + "/in.off --base-faces 32 --levels 1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("it is the input"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(d + "/m.h5"), model_bytes);
  fs::remove_all(d);
}

TEST(ToolSafety, IntegerOptionsAreParsedStrictly) {
  for (const char* bad : {"--shard 0.5/2", "--shard 1e0/2", "--columns 0:2.5", "--levels 2.0", "--block-vertices 3x"}) {
    const ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --quiet " + bad +
                          " --output /tmp/dgf_safety_never.h5");
    EXPECT_EQ(r.status, 1) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("is not an integer"), std::string::npos) << bad << ": " << r.output;
  }
  const ToolRun twice = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --levels 2 --output /tmp/dgf_safety_never.h5");
  EXPECT_EQ(twice.status, 1);
  EXPECT_NE(twice.output.find("option --levels is given twice"), std::string::npos) << twice.output;
  const ToolRun remesh = run(std::string(DGF_GF_REMESH) + " a.off b.off --levels 1.5");
  EXPECT_EQ(remesh.status, 1) << remesh.output;
  EXPECT_NE(remesh.output.find("'1.5' is not an integer"), std::string::npos) << remesh.output;
  EXPECT_FALSE(fs::exists("/tmp/dgf_safety_never.h5"));
}

TEST(ToolSafety, GfPrecomputeKeepsTheOldModelUntilItsSuccessorIsComplete) {
  const std::string d = fresh_dir("replace");
  const std::string out = d + "/m.h5";
  const std::string cmd = std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --quiet --output " + out;
  ASSERT_EQ(run(cmd).status, 0);
  const std::string old = slurp(out);
  // a rerun that fails (a full disk) leaves the old model as it was
  const ToolRun failed = run_on_full_disk(cmd, 4);
  EXPECT_NE(failed.status, 0) << failed.output;
  EXPECT_EQ(slurp(out), old) << "the old model was lost or changed by a failed rerun";
  EXPECT_NO_THROW(load_model(out));
  // a rerun that succeeds replaces it and leaves nothing beside it
  fs::remove(out + ".partial");
  const ToolRun again = run(cmd);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NO_THROW(load_model(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
  fs::remove_all(d);
}
