// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "epclutch/io/errors.hpp"

namespace epclutch::io {

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  namespace fs = std::filesystem;
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::string name = (parent / ("." + path.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(name.data());
  auto fail = [&](const std::string& why) {
    if (fd >= 0) ::unlink(name.c_str());
    throw SimulationFailure("cannot write " + path.string() + ": " + why + "; nothing was written");
  };
  if (fd < 0) fail(std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? std::strerror(errno) : "the disk took nothing";
      ::close(fd);
      fail(why);
    }
    done += static_cast<std::size_t>(n);
  }
  // the mode a new file would have (mkstemp makes it 0600)
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0 || ::fsync(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    fail(why);
  }
  if (::close(fd) != 0) fail(std::strerror(errno));
  if (::rename(name.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(name.c_str());
    throw SimulationFailure("cannot write " + path.string() + ": " + why + "; nothing was written");
  }
}

}  // namespace epclutch::io
