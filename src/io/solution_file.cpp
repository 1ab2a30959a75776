#include "deformable_gf/io/solution_file.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "h5_io.h"
#include "deformable_gf/common/atomic_file.h"

namespace deformable_gf {
namespace {

// Refuses a result with inf or NaN: inputs far outside the model's range overflow.
void check_finite(const std::string& path, const SolutionReport& r) {
  const std::pair<const char*, bool> parts[] = {
      {"rest positions", r.rest.allFinite()},         {"displacements", r.displacement.allFinite()},
      {"tractions", r.traction.allFinite()},          {"contact force", r.contact_force.allFinite()},
      {"contact torque", r.contact_torque.allFinite()}, {"contact stiffness", r.contact_stiffness.allFinite()}};
  for (const auto& [what, ok] : parts)
    if (!ok)
      throw std::runtime_error("refusing to write '" + path + "': the " + what +
                               " are not finite (inf or NaN: the prescribed values or the shear modulus are too "
                               "large for double precision)");
}

void write_csv(const std::string& tmp, const std::string& path, const SolutionReport& r) {
  std::ofstream out(tmp);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  out.precision(12);
  const auto& f = r.contact_force;
  const auto& t = r.contact_torque;
  out << "# contact_force_N," << f.x() << "," << f.y() << "," << f.z() << "\n";
  out << "# contact_torque_Nm," << t.x() << "," << t.y() << "," << t.z() << "\n";
  for (int i = 0; i < 3; ++i)
    out << "# contact_stiffness_N_per_m_row" << i << "," << r.contact_stiffness(i, 0) << ","
        << r.contact_stiffness(i, 1) << "," << r.contact_stiffness(i, 2) << "\n";
  out << "vertex,kind,x,y,z,ux,uy,uz,px,py,pz\n";
  for (Eigen::Index v = 0; v < r.rest.cols(); ++v)
    out << v << "," << r.kind[v] << "," << r.rest(0, v) << "," << r.rest(1, v) << "," << r.rest(2, v) << ","
        << r.displacement(0, v) << "," << r.displacement(1, v) << "," << r.displacement(2, v) << ","
        << r.traction(0, v) << "," << r.traction(1, v) << "," << r.traction(2, v) << "\n";
  out.close();
  if (!out) throw std::runtime_error("error writing '" + path + "' (disk full?)");
}

void write_h5(const std::string& tmp, const std::string& path, const SolutionReport& r) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  h5::H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (file.id < 0) throw std::runtime_error("cannot create '" + path + "'");
  h5::Writer w(file, path);
  w.attr_string(file, "format", "deformable_gf solution");
  auto mat = [&](const char* name, const Eigen::MatrixXd& m) {  // stored as rows of 3
    w.dataset(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m.data(), m.cols(), m.rows(), sizeof(double));
  };
  mat("/rest_positions", r.rest);
  mat("/displacements", r.displacement);
  mat("/tractions", r.traction);
  mat("/contact_force", r.contact_force);
  mat("/contact_torque", r.contact_torque);
  const Eigen::Matrix3d kt = r.contact_stiffness.transpose();  // row-major on disk
  mat("/contact_stiffness", kt);
  std::string kinds;
  for (const auto& k : r.kind) kinds += (kinds.empty() ? "" : ",") + k;
  w.attr_string(file, "vertex_kinds", kinds);  // comma-separated, one per vertex
  h5::close_written_file(file, path);
}

}  // namespace

void write_solution(const std::string& path, const SolutionReport& r) {
  const std::string ext = path.size() > 3 ? path.substr(path.find_last_of('.') + 1) : "";
  const bool csv = ext == "csv";
  if (!csv && ext != "h5" && ext != "hdf5") throw std::runtime_error("output '" + path + "': use a .csv or .h5 file name");
  check_finite(path, r);
  write_atomically(path, [&](const std::string& tmp) {
    if (csv) write_csv(tmp, path, r);
    else write_h5(tmp, path, r);
  });
}

}  // namespace deformable_gf
