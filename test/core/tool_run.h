// Runs a command-line tool for the core tests: exit status and combined output.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace deformable_gf::test {

struct ToolRun {
  int status;
  std::string output;
};

inline ToolRun run(const std::string& cmd) {
  ToolRun r{0, ""};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  r.status = WEXITSTATUS(pclose(p));
  return r;
}

}  // namespace deformable_gf::test
