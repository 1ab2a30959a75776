// The model is finished only through build_model: it derives the vertex indices from
// the partition and refuses anything inconsistent; an edit after that is caught by
// validate(), which every solver runs. Reciprocity is what the precompute declared,
// stored in the file, not read from the method's name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/model/model_health.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

std::string build_error(GFModel draft) {
  try {
    build_model(std::move(draft));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ModelBuilder, DerivesTheIndicesFromThePartition) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float32).model;
  GFModel sub = m;
  sub.columns.assign(m.free.begin() + 3, m.free.begin() + 9);  // a contactable subset
  const GFModel built = build_model(sub);
  for (int v = 0; v < built.num_vertices(); ++v) {
    const auto f = std::find(built.free.begin(), built.free.end(), v);
    const auto x = std::find(built.fixed.begin(), built.fixed.end(), v);
    EXPECT_EQ(built.free_index()[v], f == built.free.end() ? -1 : static_cast<int>(f - built.free.begin())) << v;
    EXPECT_EQ(built.fixed_index()[v], x == built.fixed.end() ? -1 : static_cast<int>(x - built.fixed.begin())) << v;
    const bool col = std::find(sub.columns.begin(), sub.columns.end(), v) != sub.columns.end();
    EXPECT_EQ(built.has_column(v), col) << v;
  }
  // the copy before build_model still carries the full model's column mask: stale
  EXPECT_NE(sub.validate().find("derived column mask disagrees"), std::string::npos) << sub.validate();
  EXPECT_EQ(built.validate(), "");
}

TEST(ModelBuilder, AModelEditedAfterBuildingIsRefusedBySolvers) {
  GFModel m = *test::nodule_fixture(2, GFPrecision::Float32).model;
  // move one free vertex into the support without rebuilding: the indices are stale
  const int v = m.free.back();
  m.free.pop_back();
  m.fixed.push_back(v);
  std::sort(m.fixed.begin(), m.fixed.end());
  EXPECT_NE(m.validate().find("derived vertex indices disagree"), std::string::npos) << m.validate();
  EXPECT_THROW(CapacitanceSolver(std::make_shared<const GFModel>(m), 1e4), std::invalid_argument);
  // rebuilding derives them, and then the GF blocks' sizes are what is wrong
  EXPECT_NE(build_error(m).find("invalid GF model: Xi_pp is"), std::string::npos) << build_error(m);
}

TEST(ModelBuilder, RefusesABadPartitionNamingIt) {
  const GFModel& good = *test::nodule_fixture(2, GFPrecision::Float32).model;
  GFModel m = good;
  m.free[0] = m.fixed[0];  // a vertex both held and free
  EXPECT_NE(build_error(m).find("free vertex list overlaps the fixed list"), std::string::npos) << build_error(m);
  m = good;
  m.columns = {m.fixed[0]};
  EXPECT_NE(build_error(m).find("GF column list is not a sorted list of free vertices"), std::string::npos);
  m = good;
  m.free.push_back(good.num_vertices() + 5);
  EXPECT_NE(build_error(m).find("do not partition"), std::string::npos) << build_error(m);
  EXPECT_EQ(build_error(good), "");
  EXPECT_EQ(share_model(good)->validate(), "");
}

TEST(ModelBuilder, ReciprocityIsStoredAsDeclaredNotReadFromTheMethod) {
  const GFModel& fem = *test::nodule_fixture(2, GFPrecision::Float64).model;
  ASSERT_TRUE(fem.reciprocal_gf);
  const std::string path = "/tmp/dgf_test_reciprocal_" + std::to_string(::getpid()) + ".h5";
  save_model(fem, path);
  EXPECT_TRUE(load_model(path).reciprocal_gf);
  // a "fem" model whose maker declared it non-reciprocal (e.g. edited GFs) stays so
  GFModel declared = fem;
  declared.reciprocal_gf = false;
  save_model(declared, path);
  const GFModel back = load_model(path);
  EXPECT_EQ(back.provenance.method, "fem");
  EXPECT_FALSE(back.reciprocal_gf);
  EXPECT_FALSE(back.reciprocal());  // so the capacitance takes the LU path
  std::remove(path.c_str());
}

TEST(ModelBuilder, HealthFlagsAnAsymmetricModelThatDeclaresItselfReciprocal) {
  GFModel m = *test::nodule_fixture(2, GFPrecision::Float64).model;
  Eigen::MatrixXd pp = m.xi_pp.to_double();
  pp(0, 3) += 0.05 * pp.cwiseAbs().maxCoeff();  // one entry: no longer Maxwell-Betti
  m.xi_pp = GFMatrix(pp, GFPrecision::Float64);
  const ModelHealth declared = model_health(m);
  EXPECT_TRUE(declared.declared_reciprocal);
  ASSERT_EQ(declared.verdict, HealthVerdict::Warnings);
  bool named = false;
  for (const std::string& f : declared.findings) named |= f.find("declares its GFs reciprocal") != std::string::npos;
  EXPECT_TRUE(named) << health_report(declared);
  m.reciprocal_gf = false;
  const ModelHealth plain = model_health(m);
  EXPECT_FALSE(plain.declared_reciprocal);
  for (const std::string& f : plain.findings) EXPECT_EQ(f.find("declares"), std::string::npos) << f;
  EXPECT_NE(health_report(plain).find("not declared reciprocal (LU path)"), std::string::npos);
}
