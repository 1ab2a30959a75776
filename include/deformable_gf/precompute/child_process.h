// Running a library call that may crash in a forked child process. Debian's TetGen 1.5
// frees its mesh twice when it reports an error (terminatetetgen, then the tetgenmesh
// destructor), which would take the whole precompute down instead of reporting TetGen's
// reason; in a child, the crash is contained and the reason is still read.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf {

/// The child died on a signal, or exited without a result.
struct ChildCrashed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Forks; the child runs `work` with its stdout and stderr captured, and hands back the
/// bytes `work` returns; the child then ends with _exit (no destructors, no atexit).
/// Returns those bytes; `output` gets what the child printed (at most its last 4 KiB).
/// An exception thrown by `work` comes back as std::runtime_error with its message.
/// Throws ChildCrashed naming the signal and quoting the child's last output if the
/// child crashed, and std::runtime_error if fork or the temporary files fail.
std::vector<char> run_in_child(const std::function<std::vector<char>()>& work, std::string* output = nullptr);

}  // namespace deformable_gf
