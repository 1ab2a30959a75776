// make_demo_bag: writes the shipped contact sequence data/nodule_poke.bag.
// A flat rigid indenter presses down on the top of the default nodule, shifts
// sideways while stuck, and lifts off. Vertices above the indenter plane are
// constrained onto it (node-based contact, thesis 5.3); the rest stay free.
#include <deformable_gf/ContactConstraints.h>
#include <rosbag/bag.h>

#include <cmath>
#include <cstdio>

#include "deformable_gf/mesh/default_models.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_demo_bag OUTPUT.bag\n");
    return 2;
  }
  const deformable_gf::TriangleMesh mesh = deformable_gf::nodule(3).mesh;  // the default model's mesh
  const double z_top = mesh.vertices.row(2).maxCoeff();
  const int frames = 60;
  const double max_depth = 0.004, max_shift = 0.0015, rate_hz = 30.0;
  rosbag::Bag bag(argv[1], rosbag::bagmode::Write);
  for (int i = 0; i < frames; ++i) {
    double depth, shift;
    if (i < 30) { depth = max_depth * (i + 1) / 30.0; shift = 0; }                          // press
    else if (i < 45) { depth = max_depth; shift = max_shift * (i - 29) / 15.0; }           // slide, stuck
    else { depth = max_depth * (59 - i) / 15.0; shift = max_shift * (59 - i) / 15.0; }     // lift off
    deformable_gf::ContactConstraints msg;
    msg.header.seq = i;
    msg.header.stamp = ros::Time(1.0 + i / rate_hz);
    msg.header.frame_id = "deformable_object";
    const double plane = z_top - depth;
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      if (mesh.vertices(2, v) <= plane) continue;
      geometry_msgs::Vector3 d;
      d.x = shift;
      d.y = 0;
      d.z = plane - mesh.vertices(2, v);
      msg.vertex_ids.push_back(v);
      msg.displacements.push_back(d);
    }
    bag.write("contacts", msg.header.stamp, msg);
    std::printf("frame %2d: depth %.2f mm, shift %.2f mm, %zu vertices\n", i, depth * 1e3, shift * 1e3,
                msg.vertex_ids.size());
  }
  bag.close();
  return 0;
}
