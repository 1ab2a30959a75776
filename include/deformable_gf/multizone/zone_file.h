// The zone file: a multizone model's zones, seams and the frames the zones ride on, in
// YAML (docs/multizone.md#the-zone-file). The zones' GF models are separate model files
// (io/model_file.h), named relative to the zone file's folder.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

/// The `format` tag and the layout version written and read.
constexpr const char* kZoneFileFormat = "deformable_gf_zones";
constexpr int kZoneFileVersion = 1;

/// One zone as the file describes it.
struct ZoneFileEntry {
  std::string name;   ///< unique, non-empty
  /// The GF model file as written (relative to the zone file's folder, or absolute);
  /// empty for a rigid zone.
  std::string model;
  /// tf2 frame / URDF link the zone rides on; empty: the object frame.
  std::string frame;
  /// Rigid offset of the zone's model frame in `frame` [m, rad as rotation_rpy].
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  /// [Pa]; 0: not given in the file (ZoneFileOptions::default_shear_modulus_pa applies).
  double shear_modulus_pa = 0;
  /// A rigid zone's seam points [m] in its frame (5.1.5); empty for an elastic zone.
  Eigen::Matrix3Xd rigid_points;
};

/// What read_zone_file returns: the entries in file order; the zones (models loaded, pose
/// = offset, shear modulus from the entry or the default, name) and the seams, by zone
/// index, with explicit pairs (match_tolerance seams found by find_seam / find_held_seam).
struct ZoneFile {
  std::vector<ZoneFileEntry> entries;
  std::vector<Zone> zones;
  std::vector<Seam> seams;
};

struct ZoneFileOptions {
  /// [Pa] for zones without shear_modulus (the node's own material parameter); 0: such an
  /// elastic zone is refused.
  double default_shear_modulus_pa = 0;
};

/// Reads and checks a zone file and loads its models (load_model). Throws
/// std::runtime_error naming the file, the zone or seam (index and name) and the field
/// for: a missing or unreadable file, not YAML, a wrong format tag or version, an unknown
/// or repeated key, a missing or repeated zone name, a zone with both or neither of model
/// and rigid_points, a model file that cannot be loaded (ModelFileError's message), a
/// shear modulus that is not positive and finite (or missing with no default), a
/// non-finite number, an offset that is not {translation, rotation_rpy} of 3 numbers, a
/// seam naming an unknown zone or the same zone twice, a bad kind (traction | held),
/// both or neither of pairs and match_tolerance, a pair vertex out of range or repeated,
/// match_tolerance that is not positive or between zones on different frames, and a seam
/// that find_seam / find_held_seam refuses (non-conforming, no coincident vertex...).
ZoneFile read_zone_file(const std::string& path, const ZoneFileOptions& options = {});

/// Writes a zone file atomically (common/atomic_file.h): the entries and, for each seam
/// (zone indices into `entries`), its kind and explicit pairs. Throws
/// std::invalid_argument, before writing, if `path` is one of the entries' model files
/// (resolved against `path`'s folder) or for an entry the reader would refuse (empty or
/// repeated name, both or neither of model and rigid_points, non-finite values, a
/// negative shear modulus) or a seam with a zone index out of range, the same zone
/// twice, or pair lists of different or zero length; std::runtime_error if the write
/// fails (the file is then left as it was).
void write_zone_file(const std::string& path, const std::vector<ZoneFileEntry>& entries,
                     const std::vector<Seam>& seams);

/// `model` resolved against the folder of the zone file `zone_file` (an absolute model
/// path is kept).
std::string zone_model_path(const std::string& zone_file, const std::string& model);

}  // namespace deformable_gf
