// What a probing session measured (thesis 6.2.1): per press the pressed vertex, the
// force the probe applied and the observed surface, as vertex displacements or raw
// deformed-surface points. The text file is documented in docs/file_format.md
// ("Probe measurements"); this is its reader and writer.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf {

/// A vertex seen displaced in one press.
struct ObservedDisplacement {
  int vertex = -1;
  Eigen::Vector3d u_m = Eigen::Vector3d::Zero();  ///< displacement from rest [m], object frame
};

/// One press of the probe.
struct ProbePress {
  int id = -1;       ///< unique in the session
  int vertex = -1;   ///< rest-mesh vertex pressed
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  ///< force applied to the object [N], object frame
  std::vector<ObservedDisplacement> displacements;    ///< "disp" records (unlisted vertices: unobserved)
  Eigen::Matrix3Xd points_m;  ///< "point" records: observed deformed-surface points [m]
  /// "tip" record: the probe tip's position [m], object frame, from the robot's
  /// kinematics. The tip is on the pressed vertex, so tip - rest is that vertex's
  /// displacement, known even where the probe hides the vertex from the cameras.
  bool has_tip = false;
  Eigen::Vector3d tip_m = Eigen::Vector3d::Zero();
  int line = 0;               ///< line of its "press" record in the file (0: not read from a file)
};

struct ProbeMeasurements {
  std::vector<ProbePress> presses;
};

/// Raised for a malformed measurement file; what() names the file, the line and the problem.
class ProbeFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a measurement file against a rest mesh of `num_vertices` vertices. Throws
/// ProbeFileError for every violation of the format (docs/file_format.md).
ProbeMeasurements read_probe_measurements(const std::string& path, int num_vertices);

/// Writes the format (atomically, common/atomic_file.h), values with 17 significant
/// digits so that reading gives the same doubles. Throws std::invalid_argument for a
/// press mixing displacements and points, and std::runtime_error if writing fails.
void write_probe_measurements(const ProbeMeasurements& m, const std::string& path);

}  // namespace deformable_gf
