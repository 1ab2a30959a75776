#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdio>
#include <fstream>

#include "deformable_gf/io/model_file.h"
#include "fixtures.h"
#include "load_error.h"

using namespace deformable_gf;

namespace {

using test::load_error;

std::string tmp(const std::string& name) { return "/tmp/dgf_test_" + name + ".h5"; }

void copy_file(const std::string& from, const std::string& to, long truncate_to = -1) {
  std::ifstream in(from, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (truncate_to >= 0) bytes.resize(truncate_to);
  std::ofstream(to, std::ios::binary) << bytes;
}

}  // namespace

TEST(ModelFile, RoundTripIsExactInBothPrecisions) {
  for (GFPrecision p : {GFPrecision::Float32, GFPrecision::Float64}) {
    const GFModel& m = *test::nodule_fixture(2, p).model;
    save_model(m, tmp("roundtrip"));
    const GFModel r = load_model(tmp("roundtrip"));
    EXPECT_EQ(r.mesh.vertices, m.mesh.vertices);
    EXPECT_EQ(r.mesh.faces, m.mesh.faces);
    EXPECT_EQ(r.fixed, m.fixed);
    EXPECT_EQ(r.free, m.free);
    EXPECT_EQ(r.areas, m.areas);
    EXPECT_EQ(r.length_scale_m, m.length_scale_m);
    EXPECT_EQ(r.poisson_ratio, m.poisson_ratio);
    EXPECT_EQ(r.xi_pp.precision(), p);
    EXPECT_EQ(r.xi_pp.to_double(), m.xi_pp.to_double());
    EXPECT_EQ(r.xi_up.to_double(), m.xi_up.to_double());
    EXPECT_EQ(r.provenance.method, "fem");
    EXPECT_EQ(r.provenance.mesh_hash, m.provenance.mesh_hash);
    EXPECT_EQ(r.provenance.tool_version, tool_version());
    EXPECT_FALSE(r.provenance.created_utc.empty());
  }
  std::remove(tmp("roundtrip").c_str());
}

TEST(ModelFile, TruncatedFileIsRefused) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float32).model;
  save_model(m, tmp("good"));
  std::ifstream in(tmp("good"), std::ios::binary | std::ios::ate);
  const long size = in.tellg();
  for (long keep : {size / 2, size - 100, 10L}) {
    copy_file(tmp("good"), tmp("truncated"), keep);
    const std::string err = load_error(tmp("truncated"));
    EXPECT_NE(err.find(tmp("truncated")), std::string::npos) << "keep " << keep << ": " << err;
    EXPECT_TRUE(err.find("truncated") != std::string::npos || err.find("corrupted") != std::string::npos) << err;
  }
  std::remove(tmp("truncated").c_str());
}

TEST(ModelFile, CorruptedGFDataIsDetected) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float32).model;
  save_model(m, tmp("good"));
  // Flip bytes well inside the file, where the large GF dataset lives.
  std::fstream f(tmp("good"), std::ios::binary | std::ios::in | std::ios::out | std::ios::ate);
  const long size = f.tellg();
  f.seekp(size * 2 / 3);
  const char junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  f.write(junk, 8);
  f.close();
  const std::string err = load_error(tmp("good"));
  EXPECT_NE(err.find("checksum mismatch"), std::string::npos) << err;
}

TEST(ModelFile, UnknownVersionIsRefusedNotMisread) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float32).model;
  save_model(m, tmp("version"));
  {
    hid_t file = H5Fopen(tmp("version").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    hid_t a = H5Aopen(file, "format_version", H5P_DEFAULT);
    const int32_t v = 99;
    H5Awrite(a, H5T_NATIVE_INT32, &v);
    H5Aclose(a);
    H5Fclose(file);
  }
  const std::string err = load_error(tmp("version"));
  EXPECT_NE(err.find("format version 99 is not supported"), std::string::npos) << err;
  std::remove(tmp("version").c_str());
}

TEST(ModelFile, FilesThatAreNotModelsAreRefused) {
  std::ofstream(tmp("text")) << "this is not a model\n";
  EXPECT_NE(load_error(tmp("text")).find("not an HDF5 file"), std::string::npos);
  {
    hid_t file = H5Fcreate(tmp("other").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(file);
  }
  EXPECT_NE(load_error(tmp("other")).find("not a deformable_gf GF model"), std::string::npos);
  EXPECT_NE(load_error("/nonexistent/model.h5").find("does not exist"), std::string::npos);
  std::remove(tmp("text").c_str());
  std::remove(tmp("other").c_str());
}

// A GFMatrix holding only some columns reads as the dense matrix with the others zero.
TEST(GFMatrixColumns, StoredColumnsReadAsTheDenseMatrixWithZeros) {
  const Eigen::MatrixXd stored = Eigen::MatrixXd::Random(7, 3);
  const std::vector<Eigen::Index> at = {1, 4, 5};
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(7, 6);
  for (size_t k = 0; k < at.size(); ++k) dense.col(at[k]) = stored.col(k);
  const GFMatrix g = GFMatrix::with_columns(stored, at, 6);
  EXPECT_EQ(g.cols(), 6);
  EXPECT_EQ(g.slot(4), 1);
  EXPECT_EQ(g.slot(0), -1);
  EXPECT_EQ((g.to_double() - dense).norm(), 0);
  const std::vector<Eigen::Index> rows = {0, 3, 6}, cols = {0, 1, 5, 2};
  EXPECT_EQ((g.gather(rows, cols) - dense(rows, cols)).norm(), 0);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(4);
  EXPECT_LT((g.multiply_columns(cols, x) - dense(Eigen::all, cols) * x).norm(), 1e-14);
  EXPECT_LT((g.multiply_block(rows, cols, x) - dense(rows, cols) * x).norm(), 1e-14);
  test::expect_msg([&] { GFMatrix::with_columns(stored, {4, 1, 5}, 6); }, "must ascend");
  test::expect_msg([&] { GFMatrix::with_columns(stored, {1, 4}, 6); }, "2 column indices for 3 stored columns");
}
