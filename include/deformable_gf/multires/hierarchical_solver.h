// The hierarchical CMA with graceful degradation (thesis 3.6, 3.6.2).
//
// One CapacitanceSolver per constraint level l over the level-l hierarchical model
// (every free vertex of level <= l constrained by its hierarchical basis function,
// multires/hierarchical_gf.h), built on first use from the point-GF model by the
// refinement relation (3.79), or given ready-made (a model computed directly from
// (3.83), gf_precompute --hierarchical-level). Each level keeps its own capacitance
// inverse and cache, so a coarser level stays warm for the next degradation (3.6.1:
// fewer, smaller capacitance matrices cache better).
//
// Graceful degradation (3.6.2): before an update, the calibrated cost model (2.3.7)
// predicts the seconds of moving level H's inverse to the new constraint set (update or
// refactor, whichever is cheaper); over the time budget, the set is resolved on H-1 or
// lower, where level l keeps the constrained vertices of level <= l (node-based
// constraints, 5.3). Every solve reports the level in force.
#pragma once

#include <memory>
#include <vector>

#include "deformable_gf/capacitance/cost_model.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multires/hierarchical_basis.h"

namespace deformable_gf {

class HierarchicalSolver {
 public:
  /// Levels 0..L of `basis` over the point-GF model `fine` (level L is `fine` itself); a
  /// model of a contactable subset has only level L (the coarse hats need every column).
  /// Throws std::invalid_argument if the basis and model sizes differ, the model is
  /// invalid or already hierarchical, or G is not positive.
  HierarchicalSolver(std::shared_ptr<const GFModel> fine, std::shared_ptr<const HierarchicalBasis> basis,
                     double shear_modulus_pa);
  /// A model that holds the hierarchical columns of one level only (column_level uniform):
  /// that level is the only one. Throws std::invalid_argument if it is not such a model.
  HierarchicalSolver(std::shared_ptr<const GFModel> level_model, double shear_modulus_pa);

  int finest_level() const { return finest_; }
  /// Levels this solver can constrain on (ascending).
  const std::vector<int>& levels() const { return available_; }
  /// The level used when none is given; -1 selects the finest available. Throws
  /// std::invalid_argument naming the level ("above the model's finest level L").
  void set_level(int level);
  int level() const { return level_; }

  /// The solver of a level (built on first use). Throws like set_level for a level
  /// this solver does not have.
  CapacitanceSolver& solver(int level);
  CapacitanceSolver& solver() { return solver(level_); }
  std::shared_ptr<const GFModel> model(int level);
  /// Vertex id -> may be constrained on `level` (free and of level <= level).
  std::vector<char> level_mask(int level) const;
  /// The vertices of S that exist on `level` (the level's nodes), in S's order.
  std::vector<int> restrict_to_level(const std::vector<int>& S, int level) const;

  /// Applied to every level's solver (now and when built): `cost` to all, or `spd` to
  /// reciprocal (Cholesky) levels and `general` to the others (hierarchical levels use LU).
  void set_cost_model(const CostModel& cost) { set_cost_models(cost, cost); }
  void set_cost_models(const CostModel& spd, const CostModel& general);
  void set_gravity(const Eigen::Vector3d& gravity_mps2, double density_kgm3);

  /// Predicted seconds (2.3.7) of moving `level`'s inverse from its current set to S
  /// (whole vertices) plus `normal_count` normal-only constraints: the cheaper of
  /// updating and refactoring.
  double predicted_seconds(int level, const std::vector<int>& S, size_t normal_count = 0);

  struct LevelChoice {
    int level = 0;                 ///< level chosen
    double predicted_seconds = 0;  ///< at that level
    bool within_budget = true;     ///< false: even the coarsest level is predicted over budget
  };
  /// From `from` (-1: the finest) down, the first level whose predicted cost for S
  /// restricted to it is within `budget_seconds` (<= 0: no budget, `from` itself).
  LevelChoice choose_level(int from, const std::vector<int>& S, double budget_seconds, size_t normal_count = 0);

  struct Solved {
    int level = 0;                 ///< the constraint level in force for this solve
    double predicted_seconds = 0;  ///< its predicted update cost
    bool within_budget = true;
    std::vector<int> dropped;      ///< vertices of S that do not exist on that level
    ContactSolution solution;      ///< on the level's nodes (solution.constrained)
  };
  /// Prescribed displacements u (3 x |S|, [m]) at the vertices S: resolved on the finest
  /// level from level() down that fits the budget (3.6.2); on a coarser level only the
  /// vertices of S that are nodes of it keep their constraint. Throws like
  /// CapacitanceSolver::set_constraints / solve; on throw the previous state stays.
  Solved solve(const std::vector<int>& S, const Eigen::Matrix3Xd& u, double budget_seconds = 0);

 private:
  void check_level(int level) const;
  std::shared_ptr<const GFModel> fine_;
  std::shared_ptr<const HierarchicalBasis> basis_;
  double G_;
  int finest_ = 0, level_ = 0;
  std::vector<int> available_;
  std::vector<std::shared_ptr<const GFModel>> models_;
  std::vector<std::unique_ptr<CapacitanceSolver>> solvers_;
  const CostModel& cost_of(int level) const;
  CostModel cost_spd_, cost_general_;
  bool has_cost_ = false;
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
  double density_ = 0;
};

}  // namespace deformable_gf
