#include "common/atomic_output.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <system_error>

#include "common/error.h"

namespace voiceface {
namespace fs = std::filesystem;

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

AtomicOutput::AtomicOutput(fs::path target, Overwrite overwrite) : target_(std::move(target)) {
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (fs::is_directory(target_, ec))
      throw OutputError(file_message(target_.string(), "is a directory"));
    if (overwrite == Overwrite::refuse)
      throw OutputError(file_message(target_.string(), "already exists (pass --overwrite to replace it)"));
  }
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

void AtomicOutput::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw OutputError(file_message(target_.string(), "cannot move finished file into place: " + ec.message()));
  committed_ = true;
}

void write_file_atomically(const fs::path& path, Overwrite overwrite, const std::function<void(std::ostream&)>& write) {
  AtomicOutput output(path, overwrite);
  std::ofstream file(output.temp_path(), std::ios::binary);
  if (!file) throw OutputError(file_message(path.string(), std::string("cannot create: ") + std::strerror(errno)));
  write(file);
  file.close();
  if (!file) throw OutputError(file_message(path.string(), "writing failed (disk full?)"));
  output.commit();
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

}  // namespace voiceface
