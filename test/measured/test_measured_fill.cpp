// Unobserved entries (thesis 6.2.2) and odd-vertex columns (6.2.3) against the FEM truth.
#include <gtest/gtest.h>

#include "deformable_gf/measured/laplace_fill.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"
#include "measured_fixture.h"

namespace deformable_gf::test {
namespace {

TEST(LaplaceFill, ReproducesAHarmonicFunctionOnAPath) {
  // the graph Laplacian's harmonic functions on a strip of triangles are linear in the
  // position along it: known ends, filled middle
  TriangleMesh strip;
  const int k = 6;
  strip.vertices.resize(3, 2 * k);
  for (int i = 0; i < k; ++i) {
    strip.vertices.col(2 * i) = Eigen::Vector3d(i, 0, 0);
    strip.vertices.col(2 * i + 1) = Eigen::Vector3d(i, 1, 0);
  }
  strip.faces.resize(3, 2 * (k - 1));
  for (int i = 0; i + 1 < k; ++i) {
    strip.faces.col(2 * i) = Eigen::Vector3i(2 * i, 2 * i + 2, 2 * i + 1);
    strip.faces.col(2 * i + 1) = Eigen::Vector3i(2 * i + 1, 2 * i + 2, 2 * i + 3);
  }
  std::vector<char> known(2 * k, 0);
  Eigen::MatrixXd v = Eigen::MatrixXd::Constant(2 * k, 1, 99.0);
  for (int e : {0, 1}) {
    known[e] = known[2 * k - 2 + e] = 1;
    v(e, 0) = 0;
    v(2 * k - 2 + e, 0) = 1;
  }
  EXPECT_EQ(laplace_fill(uniform_laplacian(strip), known, v), 0);
  // direct solve of the same system, independently assembled as a dense matrix
  Eigen::MatrixXd L = Eigen::MatrixXd(uniform_laplacian(strip));
  for (int i = 0; i < 2 * k; ++i) EXPECT_NEAR(L.row(i).sum(), 0.0, 1e-15);
  for (int i = 0; i < 2 * k; ++i) {
    if (!known[i]) {
      EXPECT_NEAR((L.row(i) * v)(0), 0.0, 1e-12) << "vertex " << i;
    }
  }
  for (int i = 0; i < 2 * k; ++i) EXPECT_GE(v(i, 0), -1e-12);  // maximum principle
  for (int i = 0; i < 2 * k; ++i) EXPECT_LE(v(i, 0), 1 + 1e-12);
}

// Estimate with 30% of the free vertices unseen in every press at a vertex (the camera
// does not move while one vertex is pressed): error on the unseen rows.
struct OcclusionCase {
  std::shared_ptr<const GFModel> truth = truth_model(2);
  ProbeMeasurements m;
  OcclusionCase() {
    SessionOptions s;
    s.occluded = 0.3;
    m = probe_session(*truth, s);
  }
  // RMS error over the unseen entries and the RMS of the true values there
  ColumnError error(bool fill) const {
    MeasuredModelOptions o = estimate_options(*truth);
    o.laplace_fill = fill;
    const GFModel est = estimate_measured_model(rest_mesh(*truth), m, o);
    const Eigen::MatrixXd a = all_vertex_gf(est), b = all_vertex_gf(*truth);
    double e = 0, t = 0;
    long count = 0;
    for (size_t p = 0; p < m.presses.size(); p += 3) {
      const int j = m.presses[p].vertex;
      std::vector<char> seen(truth->num_vertices(), 0);
      for (const auto& d : m.presses[p].displacements) seen[d.vertex] = 1;
      for (int i : truth->free)
        if (!seen[i]) {
          e += (a.block<3, 3>(3 * i, 3 * j) - b.block<3, 3>(3 * i, 3 * j)).squaredNorm();
          t += b.block<3, 3>(3 * i, 3 * j).squaredNorm();
          count += 9;
        }
    }
    return {std::sqrt(e / count), std::sqrt(t / count)};
  }
};

// The bound the fill must meet: error on the unseen entries below 40% of their size
// (zeros, by construction, make it 100%).
constexpr double kFillBound = 0.4;

TEST(LaplaceFill, FillsUnobservedEntriesWithinTheBound) {
  const ColumnError e = OcclusionCase().error(true);
  RecordProperty("fill_relative_error", std::to_string(e.rms / e.truth_rms));
  EXPECT_LT(e.rms, kFillBound * e.truth_rms) << "fill error " << e.rms << " of " << e.truth_rms;
}

TEST(LaplaceFill, LeavingZerosFailsTheBound) {
  const ColumnError e = OcclusionCase().error(false);
  EXPECT_GT(e.rms, kFillBound * e.truth_rms);
  EXPECT_NEAR(e.rms, e.truth_rms, 1e-12 * e.truth_rms);
}

// Press the vertices of the coarser levels only and infer the finest level's odd
// vertices from their parent edges (6.2.3); error of the inferred columns.
struct OddCase {
  std::shared_ptr<const GFModel> truth = truth_model(3);
  std::vector<int> odd;
  ProbeMeasurements m;
  OddCase() {
    SessionOptions s;
    const std::vector<int> level = nodule(3).vertex_level;  // the truth's mesh, same ids
    for (int v : truth->free) (level[v] < 3 ? s.pressed : odd).push_back(v);
    m = probe_session(*truth, s);
  }
  struct Errors {
    ColumnError column, local;
    double diagonal = 0;  // RMS relative error of the diagonal blocks Xi_kk (the cusp)
    int inferred = 0;
  };
  Errors errors(OddInference mode) const {
    MeasuredModelOptions o = estimate_options(*truth);
    o.odd = mode;
    MeasuredModelReport report;
    const GFModel est = estimate_measured_model(rest_mesh(*truth), m, o, &report);
    Errors e;
    e.inferred = static_cast<int>(report.inferred.size());
    e.column = column_error(est, *truth, report.inferred);
    const Eigen::MatrixXd a = all_vertex_gf(est), b = all_vertex_gf(*truth);
    double d = 0;
    for (int k : report.inferred)
      d += (a.block<3, 3>(3 * k, 3 * k) - b.block<3, 3>(3 * k, 3 * k)).squaredNorm() /
           b.block<3, 3>(3 * k, 3 * k).squaredNorm();
    e.diagonal = std::sqrt(d / report.inferred.size());
    return e;
  }
};

TEST(OddVertexInference, ShiftedLocalResponsesBeatLinearInterpolation) {
  const OddCase c;
  const auto shifted = c.errors(OddInference::Shifted), linear = c.errors(OddInference::Linear);
  EXPECT_GT(shifted.inferred, 0);
  EXPECT_EQ(shifted.inferred, linear.inferred);
  // the cusp under the load: linear interpolation averages the peak with its
  // neighbour's response and underestimates it; shifting keeps it
  RecordProperty("diagonal_shifted", std::to_string(shifted.diagonal));
  RecordProperty("diagonal_linear", std::to_string(linear.diagonal));
  RecordProperty("column_shifted", std::to_string(shifted.column.rms / shifted.column.truth_rms));
  RecordProperty("column_linear", std::to_string(linear.column.rms / linear.column.truth_rms));
  EXPECT_LT(shifted.diagonal, 0.5 * linear.diagonal)
      << "shifted " << shifted.diagonal << " linear " << linear.diagonal;
  EXPECT_LT(shifted.column.rms, linear.column.rms)
      << "shifted " << shifted.column.rms << " linear " << linear.column.rms;
}

// The bound the inference must meet on the diagonal blocks (those decide the contact
// force of a poke at the odd vertex): 15% relative error.
constexpr double kDiagonalBound = 0.15;

TEST(OddVertexInference, ShiftedMeetsTheDiagonalBound) {
  EXPECT_LT(OddCase().errors(OddInference::Shifted).diagonal, kDiagonalBound);
}

TEST(OddVertexInference, LinearInterpolationFailsTheDiagonalBound) {
  EXPECT_GT(OddCase().errors(OddInference::Linear).diagonal, kDiagonalBound);
}

}  // namespace
}  // namespace deformable_gf::test
