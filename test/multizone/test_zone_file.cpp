// The zone file (multizone/zone_file.h): written and read back to the same zones and
// seams, seams found by coincident vertices as the cut paired them, and every bad field
// refused naming the file, the zone or seam and the field.
#include <gtest/gtest.h>

#include "deformable_gf/multizone/seam_matching.h"

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "cut_bar.h"
#include "deformable_gf/multizone/zone_file.h"

namespace deformable_gf::test {
namespace {

namespace fs = std::filesystem;

// The cut bar's zones written by write_zone_set into a fresh folder (once per run).
const fs::path& zone_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("dgf_zone_file_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    const CutBar& b = cut_bar(3, SeamKind::Traction);
    write_zone_set(d.string(), "zones.yaml", b.zones, b.problems.seams, "finger_tip", 0, {});
    return d;
  }();
  return dir;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = (zone_dir() / name).string();
  std::ofstream(p) << text;
  return p;
}

void expect_file_refused(const std::string& text, const std::string& what, double default_shear_modulus = 1e4) {
  const std::string p = write_text("bad.yaml", text);
  try {
    read_zone_file(p, {default_shear_modulus});
    FAIL() << "accepted: " << what << "\n" << text;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("zone file '" + p + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

void expect_same_seam(const Seam& got, const Seam& want, const std::string& what) {
  EXPECT_EQ(got.kind, want.kind) << what;
  EXPECT_EQ(got.zone_a, want.zone_a) << what;
  EXPECT_EQ(got.zone_b, want.zone_b) << what;
  EXPECT_EQ(got.vertices_a, want.vertices_a) << what;
  EXPECT_EQ(got.vertices_b, want.vertices_b) << what;
}

TEST(ZoneFile, WrittenZonesReadBack) {
  const CutBar& b = cut_bar(3, SeamKind::Traction);
  const std::string yaml = (zone_dir() / "zones.yaml").string();
  const ZoneFile f = read_zone_file(yaml, {2e4});
  ASSERT_EQ(f.zones.size(), b.zones.size());
  for (size_t k = 0; k < f.zones.size(); ++k) {
    EXPECT_EQ(f.entries[k].name, b.zones[k].name);
    EXPECT_EQ(f.entries[k].frame, "finger_tip");
    EXPECT_EQ(f.entries[k].model, b.zones[k].name + ".h5");
    EXPECT_EQ(f.zones[k].shear_modulus_pa, 2e4);  // none in the file: the reader's default
    EXPECT_TRUE(f.zones[k].pose.isApprox(Eigen::Isometry3d::Identity()));
    EXPECT_EQ(f.zones[k].model->mesh.vertices, b.zones[k].model->mesh.vertices);
    EXPECT_EQ(f.zones[k].model->mesh.faces, b.zones[k].model->mesh.faces);
    EXPECT_EQ(f.zones[k].model->fixed, b.zones[k].model->fixed);
  }
  ASSERT_EQ(f.seams.size(), 1u);
  EXPECT_EQ(f.seams[0].zone_a, 0);
  expect_same_seam(f.seams[0], b.problems.seams[0], "the cut's seam");
}

// Every field written and read back: offsets, frames, shear moduli, a rigid zone and a
// held seam.
TEST(ZoneFile, RoundTripOfEveryField) {
  const std::string first = (zone_dir() / "zones.yaml").string();
  ZoneFile f = read_zone_file(first, {1e4});
  f.entries[0].shear_modulus_pa = 3.5e4;
  f.entries[1].offset.translation() << 0.01, -0.02, 0.003;
  f.entries[1].offset.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  ZoneFileEntry bone;
  bone.name = "bone";
  bone.frame = "finger_link";
  bone.rigid_points = Eigen::Matrix3Xd::Random(3, 4) * 0.01;
  f.entries.push_back(bone);
  Seam held;
  held.zone_a = 1;
  held.zone_b = 2;
  held.kind = SeamKind::Held;
  held.vertices_a = {3, 7, 1, 9};
  held.vertices_b = {0, 1, 2, 3};
  f.seams.push_back(held);
  const std::string second = (zone_dir() / "every_field.yaml").string();
  write_zone_file(second, f.entries, f.seams);
  const ZoneFile g = read_zone_file(second, {1e4});
  ASSERT_EQ(g.entries.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(g.entries[k].name, f.entries[k].name);
    EXPECT_EQ(g.entries[k].model, f.entries[k].model);
    EXPECT_EQ(g.entries[k].frame, f.entries[k].frame);
    EXPECT_EQ(g.entries[k].shear_modulus_pa, f.entries[k].shear_modulus_pa);
    EXPECT_LT((g.entries[k].offset.matrix() - f.entries[k].offset.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(g.entries[k].rigid_points, f.entries[k].rigid_points);
  }
  EXPECT_EQ(g.zones[0].shear_modulus_pa, 3.5e4);
  EXPECT_TRUE(is_rigid(g.zones[2]));
  EXPECT_LT((g.zones[1].pose.matrix() - f.entries[1].offset.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  ASSERT_EQ(g.seams.size(), 2u);
  for (size_t s = 0; s < 2; ++s) expect_same_seam(g.seams[s], f.seams[s], "seam " + std::to_string(s));
}

// match_tolerance finds the pairs the cut made (find_seam: coincident vertices, the
// support's left out), an independent route to the same seam.
// match_tolerance finds the cut's pairs; with bond: surface only its rim pairs
// (surface_only_seam), and another bond is refused.
TEST(ZoneFile, MatchToleranceFindsTheCutsPairs) {
  const CutBar& b = cut_bar(3, SeamKind::Traction);
  for (const std::string bond : {"", ", bond: surface"}) {
    const std::string p = write_text("matched.yaml",
                                     "format: deformable_gf_zones\nversion: 1\nzones:\n"
                                     "  - {name: left, model: zone0.h5}\n  - {name: right, model: zone1.h5, frame: \"\"}\n"
                                     "seams:\n  - {zones: [left, right], kind: traction, match_tolerance: 1.0e-6" + bond + "}\n");
    const ZoneFile f = read_zone_file(p, {1e4});
    ASSERT_EQ(f.seams.size(), 1u);
    expect_same_seam(f.seams[0], bond.empty() ? b.problems.seams[0] : surface_only_seam(b.zones, b.problems.seams[0]),
                     "matched" + bond);
  }
  EXPECT_LT(surface_only_seam(b.zones, b.problems.seams[0]).vertices_a.size(), b.problems.seams[0].vertices_a.size());
  expect_file_refused("format: deformable_gf_zones\nversion: 1\nzones:\n  - {name: a, model: zone0.h5}\n"
                      "  - {name: b, model: zone1.h5}\nseams:\n  - {zones: [a, b], kind: traction, match_tolerance: 1.0e-6, "
                      "bond: some}\n",
                      "'some' is not all or surface");
}

TEST(ZoneFile, BadFieldsAreRefused) {
  zone_dir();
  const std::string head = "format: deformable_gf_zones\nversion: 1\n";
  const std::string two = head + "zones:\n  - {name: a, model: zone0.h5}\n  - {name: b, model: zone1.h5}\n";
  const std::string seam = "seams:\n  - {zones: [a, b], kind: traction, ";
  expect_file_refused("format: other\nversion: 1\nzones: []\n", "format: 'other' is not deformable_gf_zones");
  expect_file_refused("format: deformable_gf_zones\nversion: 2\nzones: []\n", "version: 2 is not a version");
  expect_file_refused(head + "zones: []\n", "zones: must be a non-empty list");
  expect_file_refused(head + "zone: []\n", "unknown key 'zone'");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5, colour: red}\n", "zones[0]: unknown key 'colour'");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5}\n  - {name: a, model: zone1.h5}\n",
                      "zones[1] (a).name: zone 'a' is named twice");
  expect_file_refused(head + "zones:\n  - {model: zone0.h5}\n", "zones[0].name: missing");
  expect_file_refused(head + "zones:\n  - {name: a, model: nothing.h5}\n", "zones[0] (a).model:");
  expect_file_refused(head + "zones:\n  - {name: a}\n", "zones[0] (a): give exactly one of model");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5, rigid_points: [[0, 0, 0]]}\n",
                      "zones[0] (a): give exactly one of model");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5, shear_modulus: -1}\n",
                      "zones[0] (a).shear_modulus: must be positive");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5, offset: {translation: [0, .nan, 0]}}\n",
                      "zones[0] (a).offset.translation[1]: is not finite");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5, offset: {rotation: [0, 0, 0]}}\n",
                      "zones[0] (a).offset: unknown key 'rotation'");
  expect_file_refused(head + "zones:\n  - {name: r, rigid_points: [[0, 0, .inf]]}\n",
                      "zones[0] (r).rigid_points[0][2]: is not finite");
  expect_file_refused(two + "seams:\n  - {zones: [a, c], kind: traction, match_tolerance: 1.0e-6}\n",
                      "seams[0].zones[1]: no zone is named 'c'");
  expect_file_refused(two + "seams:\n  - {zones: [a, a], kind: traction, match_tolerance: 1.0e-6}\n",
                      "seams[0] (a, a).zones: names the same zone twice");
  expect_file_refused(two + seam + "pairs: [[0, 0]], match_tolerance: 1.0e-6}\n",
                      "seams[0] (a, b): give exactly one of pairs");
  expect_file_refused(two + "seams:\n  - {zones: [a, b], kind: traction}\n", "seams[0] (a, b): give exactly one of pairs");
  expect_file_refused(two + "seams:\n  - {zones: [a, b], kind: glued, pairs: [[0, 0]]}\n",
                      "seams[0] (a, b).kind: 'glued' is not traction or held");
  expect_file_refused(two + seam + "pairs: [[0, 100000]]}\n", "seams[0] (a, b).pairs[0][1]: vertex id 100000 is outside");
  expect_file_refused(two + seam + "pairs: [[0, 1], [0, 2]]}\n", "seams[0] (a, b).pairs[1][0]: vertex 0 of zone 'a' is paired twice");
  expect_file_refused(two + seam + "match_tolerance: 0}\n", "seams[0] (a, b).match_tolerance: must be positive");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5, frame: x}\n  - {name: b, model: zone1.h5}\n" + seam +
                          "match_tolerance: 1.0e-6}\n",
                      "the zones ride on different frames");
  // Zone 0 against itself moved away: no coincident vertex at all.
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5}\n  - {name: b, model: zone0.h5, offset: "
                             "{translation: [1, 0, 0]}}\n" + seam + "match_tolerance: 1.0e-6}\n",
                      "seams[0] (a, b).match_tolerance:");
  expect_file_refused(head + "zones:\n  - {name: a, model: zone0.h5}\n", "zones[0] (a).shear_modulus: missing", 0);
  expect_file_refused(head + "zones: [\n", "is not valid YAML");
  EXPECT_THROW(read_zone_file((zone_dir() / "absent.yaml").string()), std::runtime_error);
}

TEST(ZoneFile, WriterRefusesItsInputsAndBadEntries) {
  const ZoneFile f = read_zone_file((zone_dir() / "zones.yaml").string(), {1e4});
  const std::string model = (zone_dir() / "zone0.h5").string();
  const auto before = fs::file_size(model);
  EXPECT_THROW(write_zone_file(model, f.entries, f.seams), std::invalid_argument);
  EXPECT_EQ(fs::file_size(model), before);
  std::vector<ZoneFileEntry> twice = f.entries;
  twice[1].name = twice[0].name;
  EXPECT_THROW(write_zone_file((zone_dir() / "x.yaml").string(), twice, f.seams), std::invalid_argument);
  std::vector<Seam> bad = f.seams;
  bad[0].zone_b = 5;
  EXPECT_THROW(write_zone_file((zone_dir() / "x.yaml").string(), f.entries, bad), std::invalid_argument);
  EXPECT_FALSE(fs::exists(zone_dir() / "x.yaml"));
}

}  // namespace
}  // namespace deformable_gf::test
