#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace facet {

namespace {

std::string why(int err) {
  if (err == ENOSPC) return "the disk is full";
  return std::strerror(err);
}

// fsync of the folder makes the rename itself durable; best effort (some
// file systems refuse to open or sync a folder, and the data is already safe).
void syncFolder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, const std::string& text, Durability durability) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    const std::filesystem::path folder = path.parent_path();
    if (err == ENOENT && !folder.empty() && !std::filesystem::exists(folder))
      throw InputError(path, "cannot write: the folder " + folder.string() + " does not exist");
    throw InputError(path, "cannot open for writing: " + why(err));
  }
  std::error_code ec;
  auto fail = [&](const std::string& problem) {
    ::close(fd);
    std::filesystem::remove(tmp, ec);
    throw InputError(path, problem);
  };
  for (size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed: " + why(n < 0 ? errno : EIO));
    done += size_t(n);
  }
  if (durability == Durability::kSynced && ::fsync(fd) != 0) fail("write failed: " + why(errno));
  if (::close(fd) != 0) {
    const int err = errno;
    std::filesystem::remove(tmp, ec);
    throw InputError(path, "write failed: " + why(err));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string problem = "cannot write: " + ec.message();
    std::filesystem::remove(tmp, ec);
    throw InputError(path, problem);
  }
  if (durability == Durability::kSynced) syncFolder(path.parent_path());
}

}  // namespace facet
