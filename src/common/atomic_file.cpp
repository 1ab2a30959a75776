#include "deformable_gf/common/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace deformable_gf {
namespace {

namespace fs = std::filesystem;

std::string errno_text() { return std::strerror(errno); }

// fsync of a file or directory by name; false (errno set) on failure.
bool sync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  return ok;
}

}  // namespace

void write_atomically(const std::string& target, const std::function<void(const std::string& tmp)>& write) {
  const fs::path t(target);
  const std::string dir = t.has_parent_path() ? t.parent_path().string() : ".";
  // Same directory as the target: rename is atomic only within one filesystem.
  std::string tmp = (fs::path(dir) / ("." + t.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw std::runtime_error("cannot write '" + target + "': cannot create a temporary file in '" + dir +
                                       "': " + errno_text());
  // mkstemp makes it 0600: give it the target's mode, or what a new file would get
  struct stat st {};
  mode_t mode = 0;
  if (::stat(target.c_str(), &st) == 0) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  const bool mode_set = ::fchmod(fd, mode) == 0;
  ::close(fd);
  try {
    if (!mode_set) throw std::runtime_error("cannot write '" + target + "': chmod of the temporary failed");
    write(tmp);
    if (!sync_path(tmp, O_RDONLY))
      throw std::runtime_error("cannot write '" + target + "': fsync failed: " + errno_text());
    if (std::rename(tmp.c_str(), target.c_str()) != 0)
      throw std::runtime_error("cannot write '" + target + "': rename of the temporary file failed: " + errno_text());
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  // The rename itself is durable only once the directory is.
  if (!sync_path(dir, O_RDONLY | O_DIRECTORY))
    throw std::runtime_error("wrote '" + target + "', but fsync of its directory failed: " + errno_text());
}

void refuse_overwriting_inputs(const std::string& output, const std::vector<std::string>& inputs) {
  std::error_code ec;
  if (!fs::exists(output, ec)) return;
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    if (fs::equivalent(output, in, ec))
      throw std::invalid_argument("refusing to write '" + output + "': it is the input '" + in +
                                  "' (choose another output file)");
  }
}

}  // namespace deformable_gf
