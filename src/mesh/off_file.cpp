#include "deformable_gf/mesh/off_file.h"

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace deformable_gf {

void write_off(const std::string& path, const TriangleMesh& mesh, const std::vector<std::string>& comments) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error("cannot write OFF file '" + path + "'");
  std::fprintf(f.get(), "OFF\n");
  for (const std::string& c : comments) std::fprintf(f.get(), "# %s\n", c.c_str());
  std::fprintf(f.get(), "%d %d 0\n", mesh.num_vertices(), mesh.num_faces());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    std::fprintf(f.get(), "%.17g %.17g %.17g\n", mesh.vertices(0, v), mesh.vertices(1, v), mesh.vertices(2, v));
  for (int t = 0; t < mesh.num_faces(); ++t)
    std::fprintf(f.get(), "3 %d %d %d\n", mesh.faces(0, t), mesh.faces(1, t), mesh.faces(2, t));
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()))
    throw std::runtime_error("cannot write OFF file '" + path + "': write error");
}

}  // namespace deformable_gf
