// Models shared by the core tests, computed once per test binary.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>
#include <memory>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/precompute/fem_precompute.h"

namespace deformable_gf::test {

struct FemFixture {
  std::shared_ptr<GFModel> model;
  FemSetup setup;
};

/// Nodule with `levels` Loop steps, bottom 15% fixed, nu = 0.4, given GF precision.
inline const FemFixture& nodule_fixture(int levels, GFPrecision precision) {
  static std::map<std::pair<int, int>, FemFixture> cache;
  auto key = std::make_pair(levels, static_cast<int>(precision));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const TriangleMesh mesh = nodule(levels).mesh;
  FemOptions opt;
  opt.precision = precision;
  FemFixture f;
  f.model = std::make_shared<GFModel>(precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, nullptr, &f.setup));
  return cache.emplace(key, std::move(f)).first->second;
}

/// Expects `call()` to throw std::invalid_argument whose message contains `what`.
template <class Call>
void expect_msg(Call&& call, const std::string& what) {
  try {
    call();
    FAIL() << "accepted " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace deformable_gf::test
