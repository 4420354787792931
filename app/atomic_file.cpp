// SPDX-License-Identifier: MIT
#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace discsim {
namespace {

void removeQuietly(const std::filesystem::path& p) {
  std::error_code ignored;
  std::filesystem::remove(p, ignored);
}

/// Flushes the file's data to the device, so that the rename never publishes an empty file after
/// a power cut (the rename alone already protects against a killed process).
bool syncToDisk(const std::filesystem::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write) {
  std::filesystem::path temp = path;
  temp += ".tmp-" + std::to_string(::getpid());
  const auto fail = [&](const std::string& what) {
    const int err = errno;
    removeQuietly(temp);
    std::string message = "cannot write " + path.string() + ": " + what;
    if (err != 0) message += " (" + std::string(std::strerror(err)) + ")";
    throw std::runtime_error(message);
  };

  errno = 0;
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) fail("cannot create " + temp.string());
  try {
    write(out);
  } catch (...) {
    out.close();
    removeQuietly(temp);
    throw;
  }
  errno = 0;
  out.flush();
  if (!out) fail("write error");
  out.close();
  if (out.fail()) fail("error closing " + temp.string());
  errno = 0;
  if (!syncToDisk(temp)) fail("cannot sync " + temp.string());
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    errno = 0;
    fail("cannot rename " + temp.string() + ": " + ec.message());
  }
}

}  // namespace discsim
