#include "common/atomic_output.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <system_error>
#include <utility>

#include "common/error.h"

namespace voiceface {
namespace fs = std::filesystem;

namespace {

const char* const kAlreadyExists = "already exists (pass --overwrite to replace it)";

// A file descriptor closed on every path out; close() itself is checked by whoever needs
// its verdict (release() hands the descriptor over).
struct Descriptor {
  int fd = -1;
  explicit Descriptor(int d) : fd(d) {}
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int release() { return std::exchange(fd, -1); }
};

// rename() that fails with EEXIST instead of replacing. renameat2 is atomic; where the
// file system does not support it (EINVAL), a hard link followed by removing the old
// name gives the same guarantee for files. Directories cannot be linked: for them the
// check and the rename are two steps.
int rename_no_replace(const fs::path& from, const fs::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(from, ec))) {
    if (name_taken(to)) return EEXIST;
    return ::rename(from.c_str(), to.c_str()) == 0 ? 0 : errno;
  }
  if (::link(from.c_str(), to.c_str()) != 0) return errno;
  ::unlink(from.c_str());
  return 0;
}

}  // namespace

bool name_taken(const fs::path& path) {
  std::error_code ec;
  return fs::symlink_status(path, ec).type() != fs::file_type::not_found && !ec;
}

void ensure_writable_directory(const fs::path& dir, bool create) {
  const fs::path d = dir.empty() ? fs::path(".") : dir;
  std::error_code ec;
  if (!fs::exists(d, ec)) {
    if (!create) throw OutputError(file_message(d.string(), "output directory does not exist"));
    fs::create_directories(d, ec);
    if (ec) throw OutputError(file_message(d.string(), "cannot create directory: " + ec.message()));
  }
  if (!fs::is_directory(d, ec)) throw OutputError(file_message(d.string(), "not a directory"));
  if (::access(d.c_str(), W_OK | X_OK) != 0)
    throw OutputError(file_message(d.string(), "output directory is not writable"));
}

AtomicOutput::AtomicOutput(fs::path target, Overwrite overwrite) : target_(std::move(target)), overwrite_(overwrite) {
  std::error_code ec;
  if (fs::is_directory(target_, ec)) throw OutputError(file_message(target_.string(), "is a directory"));
  // symlink_status: a dangling link is a name the user made, not a free one.
  if (name_taken(target_) && overwrite == Overwrite::refuse)
    throw OutputError(file_message(target_.string(), kAlreadyExists));
  ensure_writable_directory(target_.parent_path(), false);
  std::random_device rd;
  const auto tag = std::to_string(rd() % 1000000u);
  temp_ = target_.parent_path() /
          ("." + target_.stem().string() + "." + tag + ".part" + target_.extension().string());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);  // best effort: nothing to report from a destructor
  }
}

void AtomicOutput::write_temp(const void* data, std::size_t size) {
  const auto fail = [&](const char* what) {
    const int error = errno;
    throw OutputError(file_message(target_.string(), std::string(what) + ": " + std::strerror(error)));
  };
  Descriptor file(::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666));
  if (file.fd < 0) fail("cannot create");
  const auto* bytes = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t wrote = ::write(file.fd, bytes, size);
    if (wrote < 0 && errno == EINTR) continue;
    if (wrote <= 0) {
      if (wrote == 0) errno = ENOSPC;
      fail("cannot write");
    }
    bytes += wrote;
    size -= static_cast<std::size_t>(wrote);
  }
  // Some file systems (NFS, quotas) report a full disk only here.
  if (::close(file.release()) != 0) fail("cannot write");
}

void AtomicOutput::commit() {
  move_into_place(temp_, target_, overwrite_);
  committed_ = true;
}

void write_file_atomically(const fs::path& path, Overwrite overwrite, const std::function<void(std::ostream&)>& write) {
  AtomicOutput output(path, overwrite);
  std::ofstream file(output.temp_path(), std::ios::binary);
  if (!file) throw OutputError(file_message(path.string(), std::string("cannot create: ") + std::strerror(errno)));
  write(file);
  file.close();
  // errno still holds why the last write or the close failed (ENOSPC on a full disk).
  if (!file) throw OutputError(file_message(path.string(), std::string("cannot write: ") + std::strerror(errno)));
  output.commit();
}

void move_into_place(const fs::path& from, const fs::path& to, Overwrite overwrite) {
  if (overwrite == Overwrite::refuse) {
    // The target was free when the work started; something may have taken the name since.
    const int error = rename_no_replace(from, to);
    if (error == EEXIST || error == ENOTEMPTY) throw OutputError(file_message(to.string(), kAlreadyExists));
    if (error != 0)
      throw OutputError(file_message(to.string(), std::string("cannot move finished file into place: ") + std::strerror(error)));
    return;
  }
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw OutputError(file_message(to.string(), "cannot move finished file into place: " + ec.message()));
}

void check_outputs(const std::vector<PlannedOutput>& outputs, Overwrite overwrite) {
  std::set<fs::path> seen;
  for (const PlannedOutput& output : outputs) {
    if (!seen.insert(fs::absolute(output.path).lexically_normal()).second)
      throw UsageError(file_message(output.path.string(), "named as two different outputs"));
    if (!output.directory) {
      AtomicOutput probe(output.path, overwrite);  // exactly the checks a real write makes
      continue;
    }
    std::error_code ec;
    if (fs::exists(output.path, ec)) {
      if (!fs::is_directory(output.path, ec))
        throw OutputError(file_message(output.path.string(), "exists and is not a directory"));
      if (!fs::is_empty(output.path, ec) && overwrite == Overwrite::refuse)
        throw OutputError(file_message(output.path.string(), "is not empty (pass --overwrite to replace its frames)"));
    }
    ensure_writable_directory(output.path.has_parent_path() ? output.path.parent_path() : fs::path("."), false);
  }
}

void check_outputs_are_not_inputs(const std::vector<PlannedOutput>& outputs, const std::vector<fs::path>& inputs) {
  for (const PlannedOutput& output : outputs)
    for (const fs::path& input : inputs) {
      std::error_code ec;  // false, not an error, when either does not exist
      if (!input.empty() && fs::equivalent(input, output.path, ec))
        throw OutputError(file_message(output.path.string(), "is also an input of this command (" + input.string() +
                                                                 "); write the output elsewhere"));
    }
}

}  // namespace voiceface
