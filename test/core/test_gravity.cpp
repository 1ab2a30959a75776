// Body forces (eq. 2.19, 2.38) against direct FEM solves and Newton's third law.
#include <gtest/gtest.h>
#include <hdf5.h>

#include "deformable_gf/cma/incremental_deformation.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {
constexpr double kG = 3e4, kRho = 1100;
const Eigen::Vector3d kGravity(0.3, 0, -9.81);
}  // namespace

TEST(Gravity, SupportCarriesTheWeight) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  ASSERT_TRUE(f.model->has_gravity());
  CapacitanceSolver cma(f.model, kG);
  cma.set_gravity(kGravity, kRho);
  const ContactSolution sol = cma.solve(Eigen::Matrix3Xd(3, 0));
  const Eigen::Matrix3Xd p = cma.support_tractions(sol);
  const double L = f.model->length_scale_m;
  Eigen::Vector3d support = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < f.model->fixed.size(); ++i) support += f.model->areas(f.model->fixed[i]) * L * L * p.col(i);
  double volume = 0;  // of the tetrahedral mesh, in m^3
  Eigen::Matrix<double, 6, 12> B;
  for (int t = 0; t < f.setup.tets.tets.cols(); ++t) {
    double V = 0;
    tet_strain_matrix(f.setup.tets, t, B, V);
    volume += V * L * L * L;
  }
  const Eigen::Vector3d weight = kRho * volume * kGravity;
  EXPECT_LT((support + weight).norm(), 1e-9 * weight.norm());
  // it sags: the top moves along gravity
  const Eigen::Matrix3Xd u = cma.displacements(sol);
  int top = 0;
  for (int v = 0; v < f.model->num_vertices(); ++v) if (f.model->mesh.vertices(2, v) > f.model->mesh.vertices(2, top)) top = v;
  EXPECT_LT(u(2, top), 0);
}

TEST(Gravity, ContactUnderGravityEqualsDirectSolve) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m;
  std::vector<int> S;
  for (int v : m.free) if (m.mesh.vertices(0, v) > 0.35) S.push_back(v);  // a side patch
  ASSERT_GT(S.size(), 3u);
  const Eigen::Matrix3Xd uS = Eigen::Matrix3Xd::Constant(3, S.size(), 0.0).colwise() + Eigen::Vector3d(-1e-3, 0, 0);
  CapacitanceSolver cma(f.model, kG);
  cma.set_constraints(S);
  cma.set_gravity(kGravity, kRho);
  const ContactSolution sol = cma.solve(uS);
  // direct: body force rho g V / 4 per tetrahedron node, nondimensionalised by G L^2
  const Eigen::Vector3d gamma = kRho * L / kG * kGravity;
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
  Eigen::Matrix<double, 6, 12> B;
  for (int t = 0; t < f.setup.tets.tets.cols(); ++t) {
    double V = 0;
    tet_strain_matrix(f.setup.tets, t, B, V);
    for (int a = 0; a < 4; ++a) forces.col(f.setup.tets.tets(a, t)) += gamma * V / 4;
  }
  std::vector<int> dir = m.fixed;
  dir.insert(dir.end(), S.begin(), S.end());
  Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
  vals.rightCols(S.size()) = uS / L;
  Eigen::Matrix3Xd reactions;
  const Eigen::Matrix3Xd u = solve_dirichlet(f.setup.K, dir, vals, forces, &reactions);
  Eigen::Matrix3Xd pS(3, S.size());  // traction = (K u - f) / a at S
  for (size_t i = 0; i < S.size(); ++i)
    pS.col(i) = (reactions.col(m.fixed.size() + i) - forces.col(S[i])) / m.areas(S[i]) * kG;
  EXPECT_LT((sol.tractions - pS).norm(), 1e-8 * pS.norm());
  const Eigen::Matrix3Xd u_direct = u.leftCols(m.num_vertices()) * L;
  EXPECT_LT((cma.displacements(sol) - u_direct).norm(), 1e-8 * u_direct.norm());
  // incremental summation includes the body force too
  IncrementalDeformation inc;
  EXPECT_LT((inc.update(cma, sol) - u_direct).norm(), 1e-8 * u_direct.norm());
  // turning gravity off changes only the body-force term
  cma.set_gravity(kGravity, 0.0);
  const ContactSolution off = cma.solve(uS);
  EXPECT_GT((off.tractions - sol.tractions).norm(), 1e-3 * pS.norm());
  EXPECT_LT((inc.update(cma, off) - cma.displacements(off)).norm(), 1e-10 * u_direct.norm());
  EXPECT_THROW(cma.set_gravity(kGravity, -1.0), std::invalid_argument);
}

TEST(Gravity, VersionOneFilesLoadWithoutBodyForce) {
  GFModel m = *test::nodule_fixture(2, GFPrecision::Float32).model;
  const std::string path = "/tmp/dgf_test_v1.h5";
  save_model(m, path);
  EXPECT_EQ(load_model(path).gravity_pp, m.gravity_pp);  // round trip of the body force
  m.gravity_pp.resize(0, 0);
  m.gravity_up.resize(0, 0);
  save_model(m, path);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t a = H5Aopen(file, "format_version", H5P_DEFAULT);
  const int32_t v = 1;
  H5Awrite(a, H5T_NATIVE_INT32, &v);
  H5Aclose(a);
  H5Fclose(file);
  auto old = std::make_shared<const GFModel>(load_model(path));
  EXPECT_EQ(old->provenance.format_version, 1);
  EXPECT_FALSE(old->has_gravity());
  CapacitanceSolver cma(old, 1e4);
  EXPECT_THROW(cma.set_gravity(kGravity, kRho), std::invalid_argument);
  EXPECT_NO_THROW(cma.set_gravity(kGravity, 0.0));
  std::remove(path.c_str());
}
