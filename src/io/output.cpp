// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <sys/syscall.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <mutex>
#include <fstream>
#include <sys/resource.h>
#include <sstream>
#include <thread>
#include <vector>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "epclutch/io/errors.hpp"
#include "epclutch/parallel.hpp"

namespace epclutch::io {

double available_memory() {
  double have = 1e300;
  {
    std::ifstream f("/proc/meminfo");
    for (std::string key; f >> key;) {
      double kb = 0.0;
      f >> kb;
      if (key == "MemAvailable:") {
        have = 1024.0 * kb;
        break;
      }
      f.ignore(1 << 10, '\n');
    }
  }
  // an address-space limit: what is left of it beyond the address space in use
  rlimit lim{};
  if (::getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    double used = 0.0;
    std::ifstream f("/proc/self/status");
    for (std::string key; f >> key;) {
      if (key == "VmSize:") {
        f >> used;
        used *= 1024.0;
        break;
      }
      f.ignore(1 << 10, '\n');
    }
    have = std::min(have, std::max(0.0, static_cast<double>(lim.rlim_cur) - used));
  }
  return have;
}


namespace {
namespace fs = std::filesystem;

//! The names a marker lists (one per line).
std::vector<std::string> marker_names(const fs::path& dir) {
  std::vector<std::string> names;
  std::ifstream f(dir / OutputDir::kMarker);
  for (std::string line; std::getline(f, line);) {
    if (!line.empty()) names.push_back(line);
  }
  return names;
}

//! Whether `inner` (canonical) lies in `outer` (canonical) or is it.
bool lies_in(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin();
  for (auto i = inner.begin(); o != outer.end(); ++i, ++o) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

//! Why `dir` (an existing folder) may not be replaced, or "".
std::string replace_refusal(const fs::path& dir, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  const fs::path c = fs::canonical(dir, ec);
  if (ec) return "cannot be resolved: " + ec.message();
  if (c == c.root_path()) return "is the root folder";
  for (const auto& in : inputs) {
    std::error_code e2;
    const fs::path ci = fs::canonical(in, e2);
    if (!e2 && lies_in(ci, c)) return "holds an input of this run (" + in.string() + "); choose another --out";
  }
  const fs::path cwd = fs::canonical(fs::current_path(ec), ec);
  if (!ec) {
    // the current folder or one above it
    auto ci = cwd.begin();
    bool above = true;
    for (auto it = c.begin(); it != c.end(); ++it, ++ci) {
      if (ci == cwd.end() || *it != *ci) {
        above = false;
        break;
      }
    }
    if (above) return "is the current folder or holds it";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    const fs::path h = fs::canonical(home, ec);
    if (!ec && h == c) return "is the home folder";
  }
  const bool marked = fs::exists(c / OutputDir::kMarker, ec);
  const auto listed = marked ? marker_names(c) : std::vector<std::string>{};
  std::vector<std::string> foreign;
  for (const auto& e : fs::directory_iterator(c, ec)) {
    const std::string name = e.path().filename().string();
    if (name == OutputDir::kMarker) continue;
    if (std::find(listed.begin(), listed.end(), name) == listed.end()) foreign.push_back(name);
  }
  if (ec) return "cannot be read: " + ec.message();
  if (!foreign.empty()) {
    std::string list;
    for (std::size_t i = 0; i < foreign.size() && i < 3; ++i) list += (i ? ", " : "") + foreign[i];
    if (foreign.size() > 3) list += ", ... (" + std::to_string(foreign.size()) + " in all)";
    return "holds files epclutch did not write there (" + list + "); move them away or choose another --out";
  }
  return "";
}

bool process_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

//! When process pid started (clock ticks since boot: /proc/PID/stat, field 22); -1 where unknown.
long long process_start(long pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(f, line);
  const auto close = line.rfind(')');  // the command name may hold spaces and parentheses
  if (close == std::string::npos) return -1;
  std::istringstream in(line.substr(close + 1));
  std::string field;
  for (int i = 3; i < 22 && (in >> field); ++i) {
  }
  long long start = -1;
  return in >> start ? start : -1;
}

std::string host_name() {
  char b[256] = {};
  if (::gethostname(b, sizeof b - 1) != 0) return "?";
  return b;
}

//! What a lock records of its writer: pid, start time and host.
std::string lock_record() { return fmt::format("{} {} {}\n", ::getpid(), process_start(::getpid()), host_name()); }

//! Whether the writer a lock records still runs. A pid alive with another start time is another
//! process (the pid reused): stale. A lock of another host cannot be checked: held. A lock of an
//! older version (the pid alone) is held only by a live epclutch or Python process.
bool lock_held(const std::string& record, long& pid, std::string& host) {
  std::istringstream in(record);
  long long start = -2;
  in >> pid >> start >> host;
  if (!host.empty() && host != host_name()) return true;
  if (!process_alive(pid)) return false;
  if (start >= 0) return process_start(pid) == start;
  std::ifstream cmd("/proc/" + std::to_string(pid) + "/cmdline");
  char buf[4096] = {};
  cmd.read(buf, sizeof buf - 1);
  const std::string c(buf, static_cast<std::size_t>(std::max<std::streamsize>(0, cmd.gcount())));
  return c.find("epclutch") != std::string::npos || c.find("python") != std::string::npos;
}

// What an interrupted process removes: the temporary folder and the lock of every OutputDir alive.
// Fixed slots of plain characters, so that the signal handler reads them without allocating.
struct CleanupSlot {
  std::atomic<bool> used{false};
  char tmp[4096] = {};
  char lock[4096] = {};
};
constexpr int kCleanupSlots = 32;
CleanupSlot g_cleanup[kCleanupSlots];
std::mutex g_cleanup_mutex;

int register_cleanup(const fs::path& lock) {
  const std::lock_guard<std::mutex> guard(g_cleanup_mutex);
  const std::string l = lock.string();
  if (l.size() >= sizeof CleanupSlot::lock) return -1;
  for (int i = 0; i < kCleanupSlots; ++i) {
    auto& s = g_cleanup[i];
    if (s.used.load()) continue;
    std::memcpy(s.lock, l.c_str(), l.size() + 1);
    s.tmp[0] = '\0';
    s.used.store(true);
    return i;
  }
  return -1;  // more than 32 at once in one process: those are left to their destructors
}
void set_cleanup_tmp(int slot, const fs::path& tmp) {
  if (slot < 0) return;
  const std::string t = tmp.string();
  if (t.size() >= sizeof CleanupSlot::tmp) return;
  auto& s = g_cleanup[slot];
  s.used.store(false);
  std::memcpy(s.tmp, t.c_str(), t.size() + 1);
  s.used.store(true);
}
void release_cleanup(int slot) {
  if (slot >= 0) g_cleanup[slot].used.store(false);
}

//! Removes a folder epclutch created and the files in it (one level below too) with system calls
//! only: async-signal-safe.
void remove_tree_signal_safe(const char* dir) {
  if (dir[0] == '\0') return;
  const int fd = ::open(dir, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buf[8192];
  for (int pass = 0; pass < 64; ++pass) {
    const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
    if (n <= 0) break;
    for (long off = 0; off < n;) {
      // struct linux_dirent64: d_ino (8), d_off (8), d_reclen (2), d_type (1), d_name
      unsigned short reclen = 0;
      std::memcpy(&reclen, buf + off + 16, sizeof reclen);
      const char* name = buf + off + 19;
      if (!(name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0')))) {
        if (::unlinkat(fd, name, 0) != 0 && errno == EISDIR) {
          const int sub = ::openat(fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
          if (sub >= 0) {
            alignas(8) char b2[4096];
            for (long m; (m = ::syscall(SYS_getdents64, sub, b2, sizeof b2)) > 0;) {
              for (long o = 0; o < m;) {
                unsigned short r2 = 0;
                std::memcpy(&r2, b2 + o + 16, sizeof r2);
                const char* nm = b2 + o + 19;
                if (nm[0] != '.' || (nm[1] != '\0' && (nm[1] != '.' || nm[2] != '\0'))) ::unlinkat(sub, nm, 0);
                o += r2;
              }
            }
            ::close(sub);
          }
          ::unlinkat(fd, name, AT_REMOVEDIR);
        }
      }
      off += reclen;
    }
    ::lseek(fd, 0, SEEK_SET);
  }
  ::close(fd);
  ::rmdir(dir);
}

std::atomic<std::atomic<int>*> g_deferred{nullptr};

extern "C" void epclutch_interrupted(int sig) {
  if (std::atomic<int>* flag = g_deferred.load(); flag != nullptr && flag->load() == 0) {
    flag->store(sig);
    const char* m = "\nepclutch: stopping after the runs in progress; what is done is written (again to abandon it)\n";
    [[maybe_unused]] const auto w0 = ::write(STDERR_FILENO, m, std::strlen(m));
    return;
  }
  for (auto& s : g_cleanup) {
    if (!s.used.load()) continue;
    remove_tree_signal_safe(s.tmp);
    ::unlink(s.lock);
  }
  const char* msg = sig == SIGINT ? "\nepclutch: interrupted (SIGINT); nothing was written\n"
                                  : sig == SIGTERM ? "\nepclutch: terminated (SIGTERM); nothing was written\n"
                                                   : "\nepclutch: stopped by a signal; nothing was written\n";
  [[maybe_unused]] const auto w = ::write(STDERR_FILENO, msg, std::strlen(msg));
  ::_exit(128 + sig);
}
}  // namespace

void defer_interrupts(std::atomic<int>* flag) noexcept { g_deferred.store(flag); }

void install_interrupt_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = epclutch_interrupted;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaddset(&sa.sa_mask, SIGHUP);
  sa.sa_flags = 0;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
}

OutputDir::OutputDir(std::filesystem::path target, bool force, const std::vector<std::filesystem::path>& inputs)
    : inputs_(inputs), force_(force) {
  std::string t = target.string();
  while (t.size() > 1 && t.back() == '/') t.pop_back();  // `res/` is `res`
  target_ = t;
  if (t.empty()) throw InputError("--out", 0, 0, "", "an output folder is required");
  std::error_code ec;
  if (fs::is_symlink(target_, ec)) {
    throw InputError(target_.string(), 0, 0, "--out", "is a symbolic link; give the folder itself");
  }
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_, ec)) throw InputError(target_.string(), 0, 0, "--out", "exists and is not a folder");
    if (!force_) throw InputError(target_.string(), 0, 0, "--out", "folder exists; pass --force to replace it");
    if (const std::string why = replace_refusal(target_, inputs_); !why.empty()) {
      throw InputError(target_.string(), 0, 0, "--out", "not replaced: it " + why);
    }
  }
  const fs::path abs = fs::absolute(target_).lexically_normal();
  const fs::path parent = abs.parent_path();
  const std::string name = abs.filename().string();
  if (name.empty() || name == "." || name == "..") throw InputError(target_.string(), 0, 0, "--out", "is not a folder name");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), 0, 0, "--out", "cannot create the parent folder: " + ec.message());
  // one writer per target
  lock_ = parent / ("." + name + ".lock");
  for (int attempt = 0; attempt < 2 && !locked_; ++attempt) {
    const int fd = ::open(lock_.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd >= 0) {
      const std::string pid = lock_record();
      const bool ok = ::write(fd, pid.data(), pid.size()) == static_cast<ssize_t>(pid.size());
      ::close(fd);
      if (!ok) throw InputError(lock_.string(), 0, 0, "--out", "cannot write the lock file");
      locked_ = true;
      cleanup_slot_ = register_cleanup(lock_);
      break;
    }
    if (errno != EEXIST) throw InputError(lock_.string(), 0, 0, "--out", std::string("cannot create the lock file: ") + std::strerror(errno));
    long other = 0;
    std::string host, record;
    std::getline(std::ifstream(lock_), record);
    if (lock_held(record, other, host)) {
      throw InputError(target_.string(), 0, 0, "--out",
                       "another epclutch run (pid " + std::to_string(other) + (host.empty() || host == host_name() ? "" : " on " + host) +
                           ") is writing this folder; wait for it or choose another --out (or remove " + lock_.string() +
                           " if it is not running)");
    }
    fs::remove(lock_, ec);  // its writer is gone: take the lock over
  }
  if (!locked_) throw InputError(lock_.string(), 0, 0, "--out", "cannot take the lock");
  // with the lock held no other writer of this target runs: a temporary folder of its name is
  // what a killed one left (kill -9 runs no cleanup)
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("." + name + ".tmp.", 0) == 0 && e.is_directory(ec) && !e.is_symlink(ec)) fs::remove_all(e.path(), ec);
  }
  std::string pattern = (parent / ("." + name + ".tmp.XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    const std::string why = std::strerror(errno);
    release_cleanup(cleanup_slot_);
    cleanup_slot_ = -1;
    fs::remove(lock_, ec);
    locked_ = false;
    throw InputError(parent.string(), 0, 0, "--out", "cannot create the output folder: " + why);
  }
  tmp_ = pattern;
  set_cleanup_tmp(cleanup_slot_, tmp_);
}

OutputDir::~OutputDir() {
  release_cleanup(cleanup_slot_);
  std::error_code ec;
  if (!committed_ && !tmp_.empty()) fs::remove_all(tmp_, ec);
  if (locked_) fs::remove(lock_, ec);
}

void OutputDir::commit() {
  std::error_code ec;
  std::string names;
  for (const auto& e : fs::directory_iterator(tmp_, ec)) names += e.path().filename().string() + "\n";
  write_text_file(tmp_ / kMarker, names);
  if (fs::exists(target_, ec)) {
    // replaced only as checked at the start, and only if it is still what it was then
    if (const std::string why = replace_refusal(target_, inputs_); !force_ || !why.empty()) {
      throw SimulationFailure(target_.string() + ": not replaced: " + (why.empty() ? std::string("it appeared during the run") : "it " + why) +
                              "; the results were not kept");
    }
    fs::remove_all(target_, ec);
    if (ec) throw SimulationFailure(target_.string() + ": cannot remove the previous output: " + ec.message());
  }
  fs::rename(tmp_, target_, ec);
  if (ec) throw SimulationFailure("cannot move the results into " + target_.string() + ": " + ec.message());
  committed_ = true;
}

void write_text_file(const std::filesystem::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw SimulationFailure("cannot write " + path.string() + ": " + std::strerror(errno) + "; nothing was kept");
}

namespace {
//! Rows [begin, end) of the trace as CSV text.
std::string format_rows(const sim::Trace& t, std::size_t begin, std::size_t end) {
  const std::size_t m = t.names.size();
  std::string buf;
  buf.reserve((end - begin) * m * 12);
  char num[32];
  for (std::size_t r = begin; r < end; ++r) {
    for (std::size_t c = 0; c < m; ++c) {
      if (c) buf += ',';
      const auto res = std::to_chars(num, num + sizeof num, t.columns[c][r]);
      buf.append(num, res.ptr);
    }
    buf += '\n';
  }
  return buf;
}
}  // namespace

void write_trace_csv(std::ostream& out, const sim::Trace& t, unsigned threads) {
  std::string header;
  for (std::size_t i = 0; i < t.names.size(); ++i) header += (i ? "," : "") + t.names[i];
  header += '\n';
  out << header;
  // Formatting numbers dominates; long traces are formatted in blocks on up to 4 threads and
  // written in order, so the bytes do not depend on the thread count.
  const std::size_t n = t.rows();
  const unsigned hw = threads > 0 ? threads : std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  const std::size_t blocks = n < 20000 ? 1 : hw;
  std::vector<std::string> text(blocks);
  run_shares(static_cast<int>(blocks), [&](int i) {
    const auto b = static_cast<std::size_t>(i);
    text[b] = format_rows(t, n * b / blocks, n * (b + 1) / blocks);
  });
  for (const auto& s : text) out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

void write_trace_csv(const std::filesystem::path& path, const sim::Trace& t) {
  std::ofstream out(path, std::ios::binary);
  write_trace_csv(out, t);
  out.close();
  if (!out) throw SimulationFailure("cannot write " + path.string() + ": " + std::strerror(errno) + "; nothing was kept");
}

std::string metrics_json(const sim::Metrics& m, std::span<const ModeName> modes) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : m.items) {
    std::visit([&](const auto& x) { j[k] = x; }, v);
  }
  if (!modes.empty()) {
    nlohmann::ordered_json names = nlohmann::ordered_json::object();
    for (const auto& mode : modes) names[std::to_string(static_cast<int>(mode.code))] = std::string(mode.name);
    j["modes"] = std::move(names);
  }
  return j.dump(2) + "\n";
}

void write_metrics_json(const std::filesystem::path& path, const sim::Metrics& m, std::span<const ModeName> modes) {
  write_text_file(path, metrics_json(m, modes));
}

}  // namespace epclutch::io
