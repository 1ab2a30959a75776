// What a Simulation is configured with: material, contact, constraint levels and
// graceful degradation, safety limits of the contact solve, and the tools. SI units.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "deformable_gf/capacitance/cost_model.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/contact/urdf_tools.h"
#include "deformable_gf/model/model_health.h"

namespace deformable_gf {

/// One tool: rigid convex pieces (unilateral contact, thesis 5.3) or a 3-DOF point probe
/// (god object on the surface stiffness, 4.2).
struct SimulationTool {
  std::string name;
  std::vector<ToolPart> parts;  ///< convex pieces in the tool frame (none for a point probe)
  bool point = false;
  double static_friction = 0.3, kinetic_friction = 0.2;  ///< Coulomb coefficients of a point probe

  /// Throws std::invalid_argument: no name, a point probe with pieces or a rigid tool
  /// without, or frictions outside 0 <= kinetic <= static.
  void validate() const;
};

struct SimulationConfig {
  double shear_modulus = 1.0e4;  ///< G [Pa]; scales the unit-G GFs (footnote 9)
  double density = 0;            ///< [kg/m^3]; 0: gravity off (eq. 2.38)
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  ///< [m/s^2], object frame
  ContactMode contact_mode = ContactMode::Frictionless;
  int max_passes = 30;             ///< CMA solves (pivots) per contact solve
  int max_contact_vertices = 400;  ///< more: one constraint level coarser (3.6.2); at level 0 refused
  double max_update_seconds = 0;   ///< predicted capacitance-update budget (3.6.2, 2.3.7); 0: none
  double max_penetration = 0;      ///< [m] deepest tool accepted; 0: a quarter of the object's largest extent
  double haptic_max_stiffness = 0; ///< [N/m] clamp of the buffer model's blocks (4.35); 0: none
  double pose_timeout = 0;         ///< [s] a tool without a pose for longer leaves the contact; 0: never
  double probe_radius = 0.005;     ///< [m] pressure-mask radius of point probes and stiffness queries (4.2.2)
  double rigid_stiffness = 5000;   ///< [N/m] stiffness at the rigid support (4.31)
  /// A model file whose compliance is indefinite (model/model_health.h): refused, or
  /// symmetrised in memory, by load_model(path) before anything renders from it.
  IndefinitePolicy indefinite_model = IndefinitePolicy::Refuse;
  /// load_model(path) of a wavelet-compressed model file: false keeps its GFs compressed
  /// and solves by fast summation (thesis 3.3.4; memory near the compressed size, no
  /// decompression at load); true decompresses them into dense blocks, which point probes
  /// and stiffness queries need (they are refused on a compressed model).
  bool decompress_wavelet = false;
  std::vector<int> region_of_interest;  ///< vertices whose deformation is evaluated (2.39); empty: all
  std::vector<SimulationTool> tools;    ///< at most kMaxHapticTools
  std::optional<CostModel> cost_spd, cost_general;  ///< update-vs-refactor models (2.3.7); none: defaults

  /// Sets cost_spd and cost_general from the files `path`.spd and `path`.general, or
  /// calibrates them on this machine (CostModel::calibrate) and saves them there for the
  /// next start; returns a warning ("" if none) when they cannot be saved.
  std::string load_cost_models(const std::string& path);

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;
};

}  // namespace deformable_gf
