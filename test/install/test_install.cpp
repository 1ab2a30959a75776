// The install space is complete, and the fast-path dependency script installs what
// package.xml (the rosdep path) declares. The install space: check_install.sh installs the build into a temporary
// prefix, builds a downstream catkin package against it alone, runs a CMA solve with it
// on the installed default model and starts the installed node (see the script).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

TEST(InstallSpace, ADownstreamPackageBuildsAndTheNodeRunsFromIt) {
  const std::string cmd = std::string("bash ") + DGF_CHECK_INSTALL + " " + DGF_BUILD_DIR + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int rc = pclose(p);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("downstream: vertices"), std::string::npos) << out;
  EXPECT_NE(out.find("installed node: deformable_sim: model "), std::string::npos) << out;
}

TEST(InstallSpace, InstallDepsInstallsWhatPackageXmlDeclares) {
  const std::string cmd = std::string("/usr/bin/python3 ") + DGF_CHECK_DEPS + " " + DGF_PACKAGE_XML + " " + DGF_INSTALL_DEPS + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  EXPECT_EQ(pclose(p), 0) << out;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
