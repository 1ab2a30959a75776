// Output files that are either complete or absent: every tool and every file writer of
// the core writes through write_atomically, so a full disk, a write error or a crash
// never leaves a truncated file under the target's name.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace deformable_gf {

/// Calls `write(tmp)` to fill a fresh temporary file in the directory of `target`, then
/// fsyncs it, renames it over `target` and fsyncs the directory. If `write` throws or
/// any of these steps fails, the temporary is removed, `target` is left as it was, and
/// a std::runtime_error naming `target` (or the writer's exception) is thrown.
void write_atomically(const std::string& target, const std::function<void(const std::string& tmp)>& write);

/// Throws std::invalid_argument if `output` is the same file as one of `inputs` (by
/// filesystem identity: links and other spellings of a path count as the same file).
/// Inputs that do not exist are skipped; `output` need not exist.
void refuse_overwriting_inputs(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace deformable_gf
