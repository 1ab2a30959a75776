#include "deformable_gf/precompute/child_process.h"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>

namespace deformable_gf {
namespace {

// An unlinked temporary file shared by parent and child (no pipe to fill up).
struct TempFd {
  int fd = -1;
  TempFd() {
    char name[] = "/tmp/dgf_child_XXXXXX";
    fd = mkstemp(name);
    if (fd < 0) throw std::runtime_error(std::string("cannot create a temporary file: ") + std::strerror(errno));
    unlink(name);
  }
  ~TempFd() { if (fd >= 0) close(fd); }
  std::vector<char> read_all() const {
    std::vector<char> out;
    if (lseek(fd, 0, SEEK_SET) < 0) return out;
    char buf[65536];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) out.insert(out.end(), buf, buf + n);
    return out;
  }
};

bool write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t k = write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

}  // namespace

std::vector<char> run_in_child(const std::function<std::vector<char>()>& work, std::string* output) {
  TempFd result, printed;
  std::fflush(nullptr);  // nothing buffered may be printed twice
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // The child dies with its parent (a killed gf_precompute must not leave TetGen
    // running as an orphan); if the parent is already gone, so is the child's purpose.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(4);
    dup2(printed.fd, STDOUT_FILENO);
    dup2(printed.fd, STDERR_FILENO);
    char status = 0;
    std::vector<char> bytes;
    try {
      bytes = work();
    } catch (const std::exception& e) {
      status = 1;
      const std::string m = e.what();
      bytes.assign(m.begin(), m.end());
    } catch (...) {
      status = 1;
      const std::string m = "unknown exception";
      bytes.assign(m.begin(), m.end());
    }
    std::fflush(nullptr);
    const bool ok = write_all(result.fd, &status, 1) && write_all(result.fd, bytes.data(), bytes.size());
    _exit(ok ? 0 : 3);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  const std::vector<char> text = printed.read_all();
  std::string said(text.size() > 4096 ? text.end() - 4096 : text.begin(), text.end());
  while (!said.empty() && (said.back() == '\n' || said.back() == ' ')) said.pop_back();
  if (output) *output = said;
  const std::string quoted = said.empty() ? "" : "; it printed: \"" + said + "\"";
  if (WIFSIGNALED(st))
    throw ChildCrashed("crashed with signal " + std::to_string(WTERMSIG(st)) + " (" + strsignal(WTERMSIG(st)) + ")" +
                       quoted);
  std::vector<char> bytes = result.read_all();
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0 || bytes.empty())
    throw ChildCrashed("exited with status " + std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) +
                       " without a result" + quoted);
  const char status = bytes.front();
  bytes.erase(bytes.begin());
  if (status != 0) throw std::runtime_error(std::string(bytes.begin(), bytes.end()));
  return bytes;
}

}  // namespace deformable_gf
