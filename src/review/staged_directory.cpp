#include "review/staged_directory.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "common/error.h"

namespace voiceface::review {
namespace fs = std::filesystem;

void check_folder_output(const fs::path& folder, Overwrite overwrite) {
  std::error_code ec;
  if (overwrite == Overwrite::refuse && fs::is_directory(folder, ec) && !fs::is_empty(folder, ec))
    throw OutputError(file_message(folder.string(), "exists and is not empty (pass --overwrite to replace it)"));
  check_outputs({{folder, true}}, overwrite);
}

StagedDirectory::StagedDirectory(fs::path target, Overwrite overwrite) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();  // "kit/" names "kit"
  check_folder_output(target_, overwrite);
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  temp_ = parent / ("." + target_.filename().string() + ".part-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(temp_, ec);
  fs::create_directory(temp_, ec);
  if (ec) throw OutputError(file_message(target_.string(), "cannot create its temporary folder " + temp_.string() + ": " + ec.message()));
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void StagedDirectory::commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(target_, ec)) {
    // An empty folder or one we may replace: set it aside, move ours in, then drop it.
    old = temp_;
    old.replace_filename("." + target_.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) throw OutputError(file_message(target_.string(), "cannot replace it: " + ec.message()));
  }
  fs::rename(temp_, target_, ec);
  if (ec) {
    std::error_code ignored;
    if (!old.empty()) fs::rename(old, target_, ignored);
    throw OutputError(file_message(target_.string(), "cannot move the finished folder into place: " + ec.message()));
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

void write_file(const fs::path& path, const std::string& text, const fs::path& shown) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw OutputError(file_message(shown.string(), "cannot write"));
}

}  // namespace voiceface::review
