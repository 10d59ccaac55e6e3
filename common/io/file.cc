#include "common/io/file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace virep::io {

Result<std::string> ReadFile(const std::string& path, size_t max_bytes) {
  errno = 0;
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) {
    if (errno == ENOENT) return Status::NotFound(path + ": no such file");
    return Status::InvalidArgument(path + ": cannot open: " + std::strerror(errno));
  }
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const size_t n = std::fread(buf, 1, sizeof buf, f.get());
    if (n > 0) {
      if (text.size() + n > max_bytes) {
        return Status::InvalidArgument(path + ": larger than " + std::to_string(max_bytes >> 20) + " MiB");
      }
      text.append(buf, n);
    }
    if (n < sizeof buf) break;
  }
  if (std::ferror(f.get())) {
    // Reading a directory fails with EISDIR: that is the user's mistake, not the disk's.
    if (errno == EISDIR) return Status::InvalidArgument(path + ": is a directory");
    return Status::IoError(path + ": read error: " + std::strerror(errno));
  }
  return text;
}

}  // namespace virep::io
