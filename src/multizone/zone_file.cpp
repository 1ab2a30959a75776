#include "deformable_gf/multizone/zone_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "deformable_gf/common/atomic_file.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/io/yaml_checks.h"
#include "deformable_gf/multizone/seam_matching.h"

namespace deformable_gf {
namespace {

namespace fs = std::filesystem;

// URDF's convention: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rotation_rpy(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d ypr = R.eulerAngles(2, 1, 0);
  return Eigen::Vector3d(ypr.z(), ypr.y(), ypr.x()) + Eigen::Vector3d::Zero();  // + 0: no "-0" in the file
}

std::string zone_where(int i, const std::string& name) {
  return "zones[" + std::to_string(i) + "]" + (name.empty() ? "" : " (" + name + ")");
}

Eigen::Isometry3d read_offset(const YamlChecks& ctx, const YAML::Node& n, const std::string& where) {
  ctx.only_keys(n, where, {"translation", "rotation_rpy"});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (n["translation"]) T.translation() = ctx.vec3(n["translation"], where + ".translation");
  if (n["rotation_rpy"]) T.linear() = rpy_rotation(ctx.vec3(n["rotation_rpy"], where + ".rotation_rpy"));
  return T;
}

ZoneFileEntry read_entry(const YamlChecks& ctx, const YAML::Node& z, const std::string& w) {
  ctx.only_keys(z, w, {"name", "model", "frame", "offset", "shear_modulus", "rigid_points"});
  ZoneFileEntry e;
  e.name = ctx.text(z["name"], w + ".name");
  if (e.name.empty()) ctx.fail(w + ".name", "is empty");
  const std::string wn = w + " (" + e.name + ")";
  if (z["frame"]) e.frame = z["frame"].IsNull() ? "" : ctx.text(z["frame"], wn + ".frame");
  if (z["offset"]) e.offset = read_offset(ctx, z["offset"], wn + ".offset");
  if (z["shear_modulus"]) {
    e.shear_modulus_pa = ctx.number(z["shear_modulus"], wn + ".shear_modulus");
    if (!(e.shear_modulus_pa > 0)) ctx.fail(wn + ".shear_modulus", "must be positive");
  }
  if (static_cast<bool>(z["model"]) == static_cast<bool>(z["rigid_points"]))
    ctx.fail(wn, "give exactly one of model (an elastic zone) and rigid_points (a rigid zone)");
  if (z["model"]) {
    e.model = ctx.text(z["model"], wn + ".model");
    if (e.model.empty()) ctx.fail(wn + ".model", "is empty");
  } else {
    const YAML::Node p = z["rigid_points"];
    if (!p.IsSequence() || p.size() == 0) ctx.fail(wn + ".rigid_points", "must be a non-empty list of [x, y, z]");
    e.rigid_points.resize(3, p.size());
    for (size_t i = 0; i < p.size(); ++i)
      e.rigid_points.col(i) = ctx.vec3(p[i], wn + ".rigid_points[" + std::to_string(i) + "]");
    if (z["shear_modulus"]) ctx.fail(wn + ".shear_modulus", "a rigid zone has no material");
  }
  return e;
}

int vertex_count(const Zone& z) {
  return is_rigid(z) ? static_cast<int>(z.rigid_points.cols()) : z.model->num_vertices();
}

Seam read_pairs(const YamlChecks& ctx, const YAML::Node& s, const std::string& w, const ZoneFile& f,
               const std::map<std::string, int>& by_name, std::string& label) {
  ctx.only_keys(s, w, {"zones", "kind", "pairs", "match_tolerance", "bond"});
  const YAML::Node zn = s["zones"];
  if (!zn || !zn.IsSequence() || zn.size() != 2) ctx.fail(w + ".zones", "must be a list of two zone names");
  Seam seam;
  int* ends[2] = {&seam.zone_a, &seam.zone_b};
  for (int k = 0; k < 2; ++k) {
    const std::string name = ctx.text(zn[k], w + ".zones[" + std::to_string(k) + "]");
    const auto it = by_name.find(name);
    if (it == by_name.end()) ctx.fail(w + ".zones[" + std::to_string(k) + "]", "no zone is named '" + name + "'");
    *ends[k] = it->second;
  }
  label = w + " (" + f.entries[seam.zone_a].name + ", " + f.entries[seam.zone_b].name + ")";
  if (seam.zone_a == seam.zone_b) ctx.fail(label + ".zones", "names the same zone twice");
  const std::string kind = ctx.text(s["kind"], label + ".kind");
  if (kind == "traction") seam.kind = SeamKind::Traction;
  else if (kind == "held") seam.kind = SeamKind::Held;
  else ctx.fail(label + ".kind", "'" + kind + "' is not traction or held");
  if (static_cast<bool>(s["pairs"]) == static_cast<bool>(s["match_tolerance"]))
    ctx.fail(label, "give exactly one of pairs (explicit vertex pairs) and match_tolerance (coincident vertices)");
  if (s["pairs"]) {
    const YAML::Node p = s["pairs"];
    if (!p.IsSequence() || p.size() == 0) ctx.fail(label + ".pairs", "must be a non-empty list of [vertex_a, vertex_b]");
    std::set<int> seen[2];
    for (size_t j = 0; j < p.size(); ++j) {
      const std::string wj = label + ".pairs[" + std::to_string(j) + "]";
      if (!p[j].IsSequence() || p[j].size() != 2) ctx.fail(wj, "must be [vertex_a, vertex_b]");
      for (int k = 0; k < 2; ++k) {
        const int zone = *ends[k];
        const int v = ctx.index(p[j][k], wj + "[" + std::to_string(k) + "]", vertex_count(f.zones[zone]),
                                is_rigid(f.zones[zone]) ? "rigid point" : "vertex");
        if (!seen[k].insert(v).second)
          ctx.fail(wj + "[" + std::to_string(k) + "]", "vertex " + std::to_string(v) + " of zone '" +
                                                           f.entries[zone].name + "' is paired twice");
        (k == 0 ? seam.vertices_a : seam.vertices_b).push_back(v);
      }
    }
    return seam;
  }
  const double tol = ctx.number(s["match_tolerance"], label + ".match_tolerance");
  if (!(tol > 0)) ctx.fail(label + ".match_tolerance", "must be positive");
  if (f.entries[seam.zone_a].frame != f.entries[seam.zone_b].frame)
    ctx.fail(label + ".match_tolerance", "the zones ride on different frames ('" + f.entries[seam.zone_a].frame +
                                             "', '" + f.entries[seam.zone_b].frame +
                                             "'): their vertices can only be matched in one frame; give pairs");
  try {
    const Seam found = seam.kind == SeamKind::Traction ? find_seam(f.zones, seam.zone_a, seam.zone_b, tol)
                                                       : find_held_seam(f.zones, seam.zone_a, seam.zone_b, tol);
    seam.vertices_a = found.vertices_a;
    seam.vertices_b = found.vertices_b;
  } catch (const std::invalid_argument& e) {
    ctx.fail(label + ".match_tolerance", e.what());
  }
  return seam;
}

// A seam's pairs, then `bond: surface` (surface-only seam unknowns) applied.
Seam read_seam(const YamlChecks& ctx, const YAML::Node& s, const std::string& w, const ZoneFile& f,
               const std::map<std::string, int>& by_name) {
  std::string label;
  const Seam seam = read_pairs(ctx, s, w, f, by_name, label);
  const std::string bond = s["bond"] ? ctx.text(s["bond"], label + ".bond") : "all";
  if (bond == "all") return seam;
  if (bond != "surface") ctx.fail(label + ".bond", "'" + bond + "' is not all or surface");
  try {
    return surface_only_seam(f.zones, seam);
  } catch (const std::invalid_argument& e) {
    ctx.fail(label + ".bond", e.what());
  }
}

void check_entries(const std::vector<ZoneFileEntry>& entries, const std::vector<Seam>& seams) {
  auto bad = [](const std::string& where, const std::string& what) {
    throw std::invalid_argument("write_zone_file: " + where + ": " + what);
  };
  std::set<std::string> names;
  for (size_t i = 0; i < entries.size(); ++i) {
    const ZoneFileEntry& e = entries[i];
    const std::string w = zone_where(static_cast<int>(i), e.name);
    if (e.name.empty()) bad(w, "the name is empty");
    if (!names.insert(e.name).second) bad(w, "the name is used twice");
    if (e.model.empty() == (e.rigid_points.cols() == 0)) bad(w, "give exactly one of model and rigid_points");
    if (!e.rigid_points.allFinite() || !e.offset.matrix().allFinite()) bad(w, "non-finite values");
    if (!(e.shear_modulus_pa >= 0) || !std::isfinite(e.shear_modulus_pa)) bad(w, "the shear modulus is negative or not finite");
  }
  for (size_t s = 0; s < seams.size(); ++s) {
    const Seam& m = seams[s];
    const std::string w = "seams[" + std::to_string(s) + "]";
    const int n = static_cast<int>(entries.size());
    if (m.zone_a < 0 || m.zone_a >= n || m.zone_b < 0 || m.zone_b >= n) bad(w, "a zone index is out of range");
    if (m.zone_a == m.zone_b) bad(w, "the same zone twice");
    if (m.vertices_a.size() != m.vertices_b.size() || m.vertices_a.empty()) bad(w, "pair lists of different or zero length");
  }
}

void emit_vec3(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

}  // namespace

std::string zone_model_path(const std::string& zone_file, const std::string& model) {
  const fs::path m(model);
  if (m.is_absolute()) return model;
  return (fs::path(zone_file).parent_path() / m).lexically_normal().string();
}

ZoneFile read_zone_file(const std::string& path, const ZoneFileOptions& options) {
  const YamlChecks ctx{"zone file", path};
  const YAML::Node root = ctx.load();
  if (!root.IsMap()) ctx.fail("top level", "must be a mapping");
  ctx.no_duplicate_keys(root, "top level");
  ctx.only_keys(root, "top level", {"format", "version", "zones", "seams"});
  if (ctx.text(root["format"], "format") != kZoneFileFormat)
    ctx.fail("format", "'" + root["format"].Scalar() + "' is not " + kZoneFileFormat);
  const double version = ctx.number(root["version"], "version");
  if (version != kZoneFileVersion)
    ctx.fail("version", root["version"].Scalar() + " is not a version this reader knows (" +
                            std::to_string(kZoneFileVersion) + ")");
  const YAML::Node zones = root["zones"];
  if (!zones || !zones.IsSequence() || zones.size() == 0) ctx.fail("zones", "must be a non-empty list");
  ZoneFile f;
  std::map<std::string, int> by_name;
  for (size_t i = 0; i < zones.size(); ++i) {
    const std::string w = zone_where(static_cast<int>(i), "");
    ZoneFileEntry e = read_entry(ctx, zones[i], w);
    const std::string wn = zone_where(static_cast<int>(i), e.name);
    if (!by_name.emplace(e.name, static_cast<int>(i)).second)
      ctx.fail(wn + ".name", "zone '" + e.name + "' is named twice (also zones[" + std::to_string(by_name[e.name]) + "])");
    Zone z(nullptr, 0, e.offset, e.name);
    if (e.model.empty()) {
      z.rigid_points = e.rigid_points;
    } else {
      const std::string file = zone_model_path(path, e.model);
      try {
        z.model = std::make_shared<const GFModel>(load_model(file));
      } catch (const std::exception& ex) {
        ctx.fail(wn + ".model", ex.what());
      }
      z.shear_modulus_pa = e.shear_modulus_pa > 0 ? e.shear_modulus_pa : options.default_shear_modulus_pa;
      if (!(z.shear_modulus_pa > 0) || !std::isfinite(z.shear_modulus_pa))
        ctx.fail(wn + ".shear_modulus", "missing, and no default shear modulus was given");
    }
    f.entries.push_back(e);
    f.zones.push_back(z);
  }
  const YAML::Node seams = root["seams"];
  if (seams && !seams.IsSequence()) ctx.fail("seams", "must be a list");
  for (size_t s = 0; seams && s < seams.size(); ++s)
    f.seams.push_back(read_seam(ctx, seams[s], "seams[" + std::to_string(s) + "]", f, by_name));
  return f;
}

void write_zone_file(const std::string& path, const std::vector<ZoneFileEntry>& entries, const std::vector<Seam>& seams) {
  check_entries(entries, seams);
  std::vector<std::string> inputs;
  for (const ZoneFileEntry& e : entries)
    if (!e.model.empty()) inputs.push_back(zone_model_path(path, e.model));
  refuse_overwriting_inputs(path, inputs);

  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "format" << YAML::Value << kZoneFileFormat << YAML::Key << "version"
      << YAML::Value << kZoneFileVersion << YAML::Key << "zones" << YAML::Value << YAML::BeginSeq;
  for (const ZoneFileEntry& e : entries) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << e.name;
    if (!e.model.empty()) out << YAML::Key << "model" << YAML::Value << e.model;
    out << YAML::Key << "frame" << YAML::Value << YAML::DoubleQuoted << e.frame;
    out << YAML::Key << "offset" << YAML::Value << YAML::BeginMap << YAML::Key << "translation" << YAML::Value;
    emit_vec3(out, e.offset.translation());
    out << YAML::Key << "rotation_rpy" << YAML::Value;
    emit_vec3(out, rotation_rpy(e.offset.linear()));
    out << YAML::EndMap;
    if (e.shear_modulus_pa > 0) out << YAML::Key << "shear_modulus" << YAML::Value << e.shear_modulus_pa;
    if (e.rigid_points.cols() > 0) {
      out << YAML::Key << "rigid_points" << YAML::Value << YAML::BeginSeq;
      for (Eigen::Index i = 0; i < e.rigid_points.cols(); ++i) emit_vec3(out, e.rigid_points.col(i));
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::Key << "seams" << YAML::Value << YAML::BeginSeq;
  for (const Seam& s : seams) {
    out << YAML::BeginMap << YAML::Key << "zones" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << entries[s.zone_a].name << entries[s.zone_b].name << YAML::EndSeq;
    out << YAML::Key << "kind" << YAML::Value << (s.kind == SeamKind::Held ? "held" : "traction");
    out << YAML::Key << "pairs" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (size_t j = 0; j < s.vertices_a.size(); ++j)
      out << YAML::Flow << YAML::BeginSeq << s.vertices_a[j] << s.vertices_b[j] << YAML::EndSeq;
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("write_zone_file: " + out.GetLastError());
  const std::string text = std::string(out.c_str()) + "\n";
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write '" + tmp + "'");
  });
}

}  // namespace deformable_gf
