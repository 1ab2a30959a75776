// What load_model says about a file: "" if it loads, otherwise the ModelFileError text.
#pragma once

#include <string>

#include "deformable_gf/io/model_file.h"

namespace deformable_gf::test {

inline std::string load_error(const std::string& path) {
  try {
    load_model(path);
  } catch (const ModelFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace deformable_gf::test
