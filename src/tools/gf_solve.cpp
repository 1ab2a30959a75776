// gf_solve: one boundary-value problem on a GF model from a constraint file, for
// users' scripts and for tests. See include/deformable_gf/io/constraint_file.h.
#include <cstdio>
#include <memory>

#include "cli_args.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/io/constraint_file.h"
#include "deformable_gf/io/solution_file.h"
#include "deformable_gf/io/model_file.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  try {
    auto args = cli::parse(argc, argv, {"--help"}, {"--model", "--constraints", "--output"});
    if (args.count("--help") || !args.count("--model") || !args.count("--constraints") || !args.count("--output")) {
      std::fprintf(stderr, "usage: gf_solve --model MODEL.h5 --constraints FILE.yaml --output OUT.csv|OUT.h5\n");
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    cli::check_output(args["--output"], {args["--model"], args["--constraints"]}, false);
    auto model = std::make_shared<const GFModel>(load_model(args["--model"]));
    const ConstraintFile c = read_constraint_file(args["--constraints"], *model);
    std::vector<int> T;
    Eigen::Matrix3Xd pT;
    applied_tractions(c, *model, T, pT);

    CapacitanceSolver cma(model, c.shear_modulus);
    cma.set_constraints(c.displacement_ids);
    cma.set_gravity(c.gravity, c.density);
    const ContactSolution sol = cma.solve(c.displacements, T, pT);

    SolutionReport r;
    const int n = model->num_vertices();
    r.rest = model->mesh.vertices * model->length_scale_m;
    r.displacement = cma.displacements(sol);
    r.traction = Eigen::Matrix3Xd::Zero(3, n);
    r.kind.assign(n, "free");
    const Eigen::Matrix3Xd support = cma.support_tractions(sol);
    for (size_t i = 0; i < model->fixed.size(); ++i) {
      r.traction.col(model->fixed[i]) = support.col(i);
      r.kind[model->fixed[i]] = "fixed";
    }
    for (size_t i = 0; i < T.size(); ++i) {
      r.traction.col(T[i]) = pT.col(i);
      r.kind[T[i]] = "loaded";
    }
    for (size_t i = 0; i < sol.constrained.size(); ++i) {
      r.traction.col(sol.constrained[i]) = sol.tractions.col(i);
      r.kind[sol.constrained[i]] = "constrained";
    }
    r.contact_force = sol.force;
    r.contact_torque = sol.torque;
    // Stiffness of the contact patch under rigid translation, column k from a unit
    // displacement of every constrained vertex along k (linear: loads do not enter).
    if (!c.displacement_ids.empty()) {
      CapacitanceSolver unloaded(model, c.shear_modulus);
      unloaded.set_constraints(c.displacement_ids);
      for (int k = 0; k < 3; ++k) {
        Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, c.displacement_ids.size());
        u.row(k).setOnes();
        r.contact_stiffness.col(k) = unloaded.solve(u).force;
      }
    }
    write_solution(args["--output"], r);
    std::printf("gf_solve: %zu constrained, %zu loaded vertices; contact force [%g, %g, %g] N; wrote %s\n",
                c.displacement_ids.size(), T.size(), sol.force.x(), sol.force.y(), sol.force.z(),
                args["--output"].c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_solve: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
