// make_demo_bag: writes the shipped contact sequence data/nodule_poke.bag.
// A flat rigid indenter presses down on the top of the default nodule, shifts
// sideways while stuck, and lifts off. Each frame's contact set is made consistent
// with the deformed surface by a small active-set loop over CMA solves (node-based
// contact, thesis 5.3): free vertices whose deformed position passes the indenter
// plane join the set, constrained vertices that would pull on the indenter leave it.
//   usage: make_demo_bag MODEL.h5 OUTPUT.bag
#include <deformable_gf/ContactConstraints.h>
#include <rosbag/bag.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/io/model_file.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_demo_bag MODEL.h5 OUTPUT.bag\n");
    return 2;
  }
  auto model = std::make_shared<const GFModel>(load_model(argv[1]));
  CapacitanceSolver cma(model, 1.0);  // the active set does not depend on G
  const Eigen::Matrix3Xd x = model->mesh.vertices * model->length_scale_m;
  const double z_top = x.row(2).maxCoeff();
  const int frames = 60;
  const double max_depth = 0.004, max_shift = 0.0015, rate_hz = 30.0;
  rosbag::Bag bag(argv[2], rosbag::bagmode::Write);
  for (int i = 0; i < frames; ++i) {
    double depth, shift;
    if (i < 30) { depth = max_depth * (i + 1) / 30.0; shift = 0; }                       // press
    else if (i < 45) { depth = max_depth; shift = max_shift * (i - 29) / 15.0; }        // slide, stuck
    else { depth = max_depth * (59 - i) / 15.0; shift = max_shift * (59 - i) / 15.0; }  // lift off
    const double plane = z_top - depth;
    std::vector<int> active;
    for (int v : model->free)
      if (x(2, v) > plane) active.push_back(v);
    auto prescribed = [&](const std::vector<int>& S) {
      Eigen::Matrix3Xd u(3, S.size());
      for (size_t k = 0; k < S.size(); ++k) u.col(k) << shift, 0.0, plane - x(2, S[k]);
      return u;
    };
    int passes = 0;
    for (bool changed = true; changed && passes < 20; ++passes) {
      changed = false;
      cma.set_constraints(active);
      const ContactSolution sol = cma.solve(prescribed(active));
      const Eigen::Matrix3Xd u = cma.displacements(sol);
      std::vector<int> next;
      for (size_t k = 0; k < active.size(); ++k)
        if (sol.nodal_forces(2, k) <= 0) next.push_back(active[k]);  // pushes: stays in contact
      for (int v : model->free)
        if (x(2, v) + u(2, v) > plane + 1e-9 && !std::count(active.begin(), active.end(), v)) next.push_back(v);
      std::sort(next.begin(), next.end());
      changed = next != active;
      active = next;
    }
    ContactConstraints msg;
    msg.header.seq = i;
    msg.header.stamp = ros::Time(1.0 + i / rate_hz);
    msg.header.frame_id = "deformable_object";
    const Eigen::Matrix3Xd u = prescribed(active);
    for (size_t k = 0; k < active.size(); ++k) {
      geometry_msgs::Vector3 d;
      d.x = u(0, k);
      d.y = u(1, k);
      d.z = u(2, k);
      msg.vertex_ids.push_back(active[k]);
      msg.displacements.push_back(d);
    }
    bag.write("contacts", msg.header.stamp, msg);
    std::printf("frame %2d: depth %.2f mm, shift %.2f mm, %zu vertices (%d active-set passes)\n", i, depth * 1e3,
                shift * 1e3, active.size(), passes);
  }
  bag.close();
  return 0;
}
