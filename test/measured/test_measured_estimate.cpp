// Measured GF estimation (thesis 6.2) against the FEM truth: exactness, noise, outliers.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "deformable_gf/cma/capacitance_solver.h"
#include "measured_fixture.h"

namespace deformable_gf::test {
namespace {

TEST(MeasuredEstimate, NoiseFreeFullyObservedEqualsTheFemGreensFunctions) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.random_directions = true;  // any three independent directions identify the block
  MeasuredModelReport report;
  const GFModel est = estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), estimate_options(*truth), &report);
  EXPECT_EQ(est.provenance.method, "measured");
  EXPECT_FALSE(est.reciprocal());
  EXPECT_TRUE(est.columns.empty());  // every free vertex pressed
  EXPECT_TRUE(report.inferred.empty());
  for (int o : est.column_origin) EXPECT_EQ(o, static_cast<int>(MeasuredColumnOrigin::Probed));
  const Eigen::MatrixXd a = est.xi_pp.to_double(), b = truth->xi_pp.to_double();
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9 * b.cwiseAbs().maxCoeff());
  EXPECT_EQ(est.free, truth->free);
}

// GF RMS error over all columns of a session with noise, k presses per direction.
double noisy_error(const GFModel& truth, int k, MeasuredModelOptions o = {}) {
  SessionOptions s;
  s.repeats = k;
  s.force_noise = 0.01;
  s.displacement_noise_m = 0.01 * peak_displacement(truth, s.force_n);
  s.seed = 100 + k;
  if (o.shear_modulus_pa == 0) o = estimate_options(truth);
  const GFModel est = estimate_measured_model(rest_mesh(truth), probe_session(truth, s), o);
  return column_error(est, truth, truth.free).rms;
}

TEST(MeasuredEstimate, ErrorShrinksAsOneOverSqrtOfRepeatedPresses) {
  const auto truth = truth_model(2);
  const double e1 = noisy_error(*truth, 1), e16 = noisy_error(*truth, 16);
  // 1/sqrt(k): e1 / e16 = 4, averaged over every entry of every column (~4e4 values)
  RecordProperty("ratio", std::to_string(e1 / e16));
  EXPECT_NEAR(e1 / e16, 4.0, 0.4) << "e1 " << e1 << " e16 " << e16;
}

TEST(MeasuredEstimate, ReportedUncertaintyMatchesTheActualError) {
  // displacement noise only: the least-squares standard errors are then exact in
  // expectation, and over every column their RMS must match the RMS of the actual
  // errors against the truth
  const auto truth = truth_model(2);
  SessionOptions s;
  s.repeats = 4;
  s.displacement_noise_m = 0.01 * peak_displacement(*truth, s.force_n);
  const GFModel est = estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), estimate_options(*truth));
  const ColumnError e = column_error(est, *truth, truth->free);
  const double reported = std::sqrt(est.column_uncertainty.squaredNorm() / est.column_uncertainty.size());
  RecordProperty("actual_over_reported", std::to_string(e.rms / reported));
  EXPECT_NEAR(e.rms / reported, 1.0, 0.2) << "actual " << e.rms << " reported " << reported;
}

TEST(MeasuredEstimate, PokeContactForceWithinTheStatedBound) {
  // A poke prescribing 2 mm at the top vertex and its ring, solved by the CMA (2.2.3)
  // with the estimated and the true model. The compliance error of the estimate is the
  // noise over sqrt(k) presses relative to the peak response: with 1% noise on the
  // force and on the displacements, the force error stays below 1% for k = 16 and is
  // larger for k = 1.
  const auto truth = truth_model(2);
  Eigen::Index top;
  truth->mesh.vertices.row(2).maxCoeff(&top);
  std::vector<int> S = {static_cast<int>(top)};
  for (int f = 0; f < truth->mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (truth->mesh.faces(c, f) == top)
        for (int d = 1; d < 3; ++d) {
          const int v = truth->mesh.faces((c + d) % 3, f);
          if (std::find(S.begin(), S.end(), v) == S.end()) S.push_back(v);
        }
  const Eigen::Matrix3Xd uS = Eigen::Vector3d(0, 0, -0.002).replicate(1, S.size());
  CapacitanceSolver exact(truth, kShearModulus);
  exact.set_constraints(S);
  const Eigen::Vector3d f_true = exact.solve(uS).force;
  auto force_error = [&](int k) {
    SessionOptions s;
    s.repeats = k;
    s.force_noise = 0.01;
    s.displacement_noise_m = 0.01 * peak_displacement(*truth, s.force_n);
    s.seed = 300 + k;
    auto est = std::make_shared<const GFModel>(
        estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), estimate_options(*truth)));
    CapacitanceSolver solver(est, kShearModulus);
    EXPECT_FALSE(solver.symmetric_path());  // measured: the LU path
    solver.set_constraints(S);
    return (solver.solve(uS).force - f_true).norm() / f_true.norm();
  };
  const double e1 = force_error(1), e16 = force_error(16);
  RecordProperty("force_error_k1", std::to_string(e1));
  RecordProperty("force_error_k16", std::to_string(e16));
  EXPECT_LT(e16, 0.01) << "k = 16";
  EXPECT_LT(e16, e1) << "k = 1: " << e1;
}

// A session with a few grossly wrong presses (the force logged at a third of what was
// applied, as a slipping probe would): the robust fit rejects them.
struct OutlierCase {
  std::shared_ptr<const GFModel> truth = truth_model(2);
  ProbeMeasurements clean, corrupted;
  std::vector<int> hit;  // vertices with a corrupted press
  OutlierCase() {
    SessionOptions s;
    s.repeats = 4;
    s.displacement_noise_m = 0.002 * peak_displacement(*truth, s.force_n);
    s.force_noise = 0.002;
    clean = probe_session(*truth, s);
    corrupted = clean;
    for (size_t p = 5; p < corrupted.presses.size(); p += corrupted.presses.size() / 6) {
      corrupted.presses[p].force_n /= 3.0;
      hit.push_back(corrupted.presses[p].vertex);
    }
  }
  double error(const ProbeMeasurements& m, bool robust) const {
    MeasuredModelOptions o = estimate_options(*truth);
    o.fit.robust = robust;
    return column_error(estimate_measured_model(rest_mesh(*truth), m, o), *truth, hit).rms;
  }
};

TEST(MeasuredEstimate, GrossOutliersDoNotMoveTheRobustEstimate) {
  const OutlierCase c;
  ASSERT_GE(c.hit.size(), 5u);
  const double clean = c.error(c.clean, true), robust = c.error(c.corrupted, true);
  RecordProperty("robust_over_clean", std::to_string(robust / clean));
  EXPECT_LT(robust, 1.2 * clean) << "clean " << clean << " with outliers " << robust;
}

TEST(MeasuredEstimate, PlainLeastSquaresFailsTheOutlierTest) {
  const OutlierCase c;
  const double clean = c.error(c.clean, false), plain = c.error(c.corrupted, false);
  RecordProperty("plain_over_clean", std::to_string(plain / clean));
  EXPECT_GT(plain, 5 * clean) << "clean " << clean << " with outliers " << plain;
}

TEST(MeasuredEstimate, NormalPressesOnlyIdentifyTheNormalResponse) {
  const auto truth = truth_model(2);
  const Eigen::Matrix3Xd normals = vertex_normals(truth->mesh);
  const Eigen::MatrixXd pp = truth->xi_pp.to_double();
  ProbeMeasurements m;
  const int j = truth->free.back();
  for (int r = 0; r < 3; ++r) {
    ProbePress p;
    p.id = r;
    p.vertex = j;
    p.force_n = -(1.0 + 0.5 * r) * normals.col(j);
    const Eigen::Matrix3Xd u = truth_displacement(*truth, pp, j, p.force_n);
    for (int v = 0; v < truth->num_vertices(); ++v) p.displacements.push_back({v, u.col(v)});
    m.presses.push_back(p);
  }
  MeasuredModelReport report;
  const GFModel est = estimate_measured_model(rest_mesh(*truth), m, estimate_options(*truth), &report);
  ASSERT_EQ(est.columns, std::vector<int>{j});
  EXPECT_EQ(est.column_origin[0], static_cast<int>(MeasuredColumnOrigin::ProbedPartial));
  ASSERT_EQ(report.pressed.size(), 1u);
  EXPECT_EQ(report.pressed[0].rank, 1);
  EXPECT_FALSE(report.warnings.empty());
  // the response to a normal load is right, to a tangential one zero
  const Eigen::MatrixXd a = all_vertex_gf(est), b = all_vertex_gf(*truth);
  const Eigen::Vector3d n = normals.col(j), t = n.unitOrthogonal();
  const Eigen::VectorXd an = a.middleCols<3>(3 * j) * n, bn = b.middleCols<3>(3 * j) * n;
  EXPECT_LT((an - bn).norm(), 1e-9 * bn.norm());
  EXPECT_LT((a.middleCols<3>(3 * j) * t).norm(), 1e-9 * bn.norm());
}

TEST(MeasuredEstimate, DetectsTheFixedRegion) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.displacement_noise_m = 1e-3 * peak_displacement(*truth, s.force_n);
  MeasuredModelOptions o = estimate_options(*truth);
  o.fixed.clear();
  o.fixed_threshold_m = 5 * s.displacement_noise_m;
  MeasuredModelReport report;
  const GFModel est = estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), o, &report);
  EXPECT_TRUE(report.fixed_detected);
  // the support's vertices and nothing that moves: every detected vertex is fixed in
  // the truth (the free vertices were pressed, so never "unmoved")
  EXPECT_EQ(est.fixed, truth->fixed);
}


// A pressed vertex sinks under the probe, out of the cameras' view: every press loses
// its own vertex's observation. Laplace's equation fills it from the neighbours and
// misses the peak under the probe; the tip record (the robot's kinematics) gives it.
TEST(MeasuredEstimate, TheProbeTipObservesThePressedVertexTheCamerasMiss) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.random_directions = true;
  ProbeMeasurements hidden = probe_session(*truth, s);
  const TriangleMesh rest = rest_mesh(*truth);
  ProbeMeasurements tipped = hidden;
  for (size_t p = 0; p < hidden.presses.size(); ++p) {
    auto& d = hidden.presses[p].displacements;
    const int v = hidden.presses[p].vertex;
    const auto own = std::find_if(d.begin(), d.end(), [&](const ObservedDisplacement& o) { return o.vertex == v; });
    ASSERT_NE(own, d.end());
    tipped.presses[p].has_tip = true;
    tipped.presses[p].tip_m = rest.vertices.col(v) + own->u_m;
    d.erase(own);
    auto& t = tipped.presses[p].displacements;  // the camera's own-vertex record is wrong: the tip wins
    std::find_if(t.begin(), t.end(), [&](const ObservedDisplacement& o) { return o.vertex == v; })->u_m *= 0.5;
  }
  const GFModel with_tip = estimate_measured_model(rest, tipped, estimate_options(*truth));
  const Eigen::MatrixXd a = with_tip.xi_pp.to_double(), b = truth->xi_pp.to_double();
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9 * b.cwiseAbs().maxCoeff());
  const GFModel filled = estimate_measured_model(rest, hidden, estimate_options(*truth));
  // the own blocks: the diagonal of the compliance
  double worst = 0;
  for (int j : truth->free) {
    const Eigen::Index c = truth->free_index()[j];
    const Eigen::Matrix3d e = filled.xi_pp.to_double().block<3, 3>(3 * c, 3 * c), t = b.block<3, 3>(3 * c, 3 * c);
    worst = std::max(worst, (e - t).norm() / t.norm());
  }
  RecordProperty("own_block_error_without_tip", std::to_string(worst));
  EXPECT_GT(worst, 0.1);
}

// sym(Xi_SS D_a^-1) and its smallest eigenvalue, computed here (Eigen, not LAPACK).
double asymmetry(const GFModel& m, double* eig_min) {
  Eigen::MatrixXd M = m.xi_pp.to_double();
  for (Eigen::Index j = 0; j < M.cols(); ++j) M.col(j) /= m.areas(m.free[j / 3]);
  const Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  *eig_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues()(0);
  return (M - M.transpose()).norm() / M.norm();
}

TEST(MeasuredEstimate, ReciprocalOptionGivesASymmetricDefiniteAndMoreAccurateModel) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.force_noise = 0.03;
  s.displacement_noise_m = 0.03 * peak_displacement(*truth, s.force_n);
  s.occluded = 0.1;
  const ProbeMeasurements m = probe_session(*truth, s);
  MeasuredModelOptions o = estimate_options(*truth);
  const GFModel plain = estimate_measured_model(rest_mesh(*truth), m, o);
  o.reciprocal = true;
  MeasuredModelReport report;
  const GFModel recip = estimate_measured_model(rest_mesh(*truth), m, o, &report);
  double eig_plain = 0, eig_recip = 0;
  EXPECT_GT(asymmetry(plain, &eig_plain), 0.01);
  EXPECT_LT(asymmetry(recip, &eig_recip), 1e-12);
  EXPECT_GT(eig_recip, 0);
  EXPECT_GE(report.raised_eigenvalues, 0);
  // averaging M_ij with M_ji halves the variance of the noise off the diagonal
  const double e_plain = column_error(plain, *truth, truth->free).rms, e_recip = column_error(recip, *truth, truth->free).rms;
  RecordProperty("error_ratio", std::to_string(e_recip / e_plain));
  EXPECT_LT(e_recip, 0.85 * e_plain) << "plain " << e_plain << " reciprocal " << e_recip;
}

}  // namespace
}  // namespace deformable_gf::test
