// One CMA solve on a model file through deformable_gf's installed headers and libraries:
// pushes the highest free vertex down by 1 mm and prints the force it takes.
#include <cstdio>
#include <memory>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/io/model_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: one_solve MODEL.h5\n");
    return 2;
  }
  using namespace deformable_gf;
  auto model = std::make_shared<const GFModel>(load_model(argv[1]));
  int top = model->free.front();
  for (int v : model->free)
    if (model->mesh.vertices(2, v) > model->mesh.vertices(2, top)) top = v;
  CapacitanceSolver cma(model, 1e4);
  cma.set_constraints({top});
  Eigen::Matrix3Xd u(3, 1);
  u << 0, 0, -0.001;
  const ContactSolution s = cma.solve(u);
  std::printf("vertices %d force_z %.9g\n", model->num_vertices(), s.force.z());
  return s.force.z() < 0 ? 0 : 1;  // pushing down takes a downward force on the object
}
