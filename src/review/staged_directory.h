#pragma once
// A folder output written whole or not at all: built as a hidden sibling
// (".NAME.part-PID") and renamed onto its target when complete. An existing target is
// replaced only when overwriting is allowed (an empty folder always is), and then only at
// the end; a failure or an interrupt removes the hidden folder and leaves the target as
// it was.
#include <filesystem>

#include "common/atomic_output.h"

namespace voiceface::review {

class StagedDirectory {
public:
  // check_outputs on the target (OutputError when it cannot be written), then creates
  // the hidden folder.
  StagedDirectory(std::filesystem::path target, Overwrite overwrite);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();

private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

// check_outputs for a folder that is replaced whole: a non-empty one that exists is
// refused without `allow` (OutputError "KIT: exists and is not empty (pass --overwrite to
// replace it)").
void check_folder_output(const std::filesystem::path& folder, Overwrite overwrite);

// Writes `text` to `path` (inside a staged folder), OutputError naming `shown` on failure.
void write_file(const std::filesystem::path& path, const std::string& text, const std::filesystem::path& shown);

}  // namespace voiceface::review
