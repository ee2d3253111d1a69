#pragma once
// Writing an output file so that readers never see half of it: write to a temporary file
// beside the target, then rename over the target on success. If the writer fails or
// throws, the destructor removes the temporary and the target is left as it was.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace voiceface {

enum class Overwrite { refuse, allow };

class AtomicOutput {
public:
  // Throws OutputError if the target exists and `overwrite` is refuse, or if its directory
  // does not exist or is not writable (checked now, before any long work starts).
  explicit AtomicOutput(std::filesystem::path target, Overwrite overwrite = Overwrite::refuse);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Where to write: "<dir>/.<name>.<random>.part<ext>", keeping the extension so that
  // libraries that pick a format by extension still do.
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }

  // Renames the temporary onto the target. Throws OutputError if that fails.
  void commit();

private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// A text (or any stream-written) file written through AtomicOutput: `write` fills the
// stream, then the file is closed, checked and renamed into place. OutputError naming
// `path` when it cannot be created or written (disk full); nothing is left behind.
void write_file_atomically(const std::filesystem::path& path, Overwrite overwrite,
                           const std::function<void(std::ostream&)>& write);

// Checks that `dir` exists (creating it when `create` is set) and is writable; throws
// OutputError naming it otherwise.
void ensure_writable_directory(const std::filesystem::path& dir, bool create);

// One output a job will write: a file (written through AtomicOutput) or a directory of
// files (PNG frames).
struct PlannedOutput {
  std::filesystem::path path;
  bool directory = false;
};

// THE check every job makes before its long work starts, so that a typo in a path fails
// in a second rather than after a minute of prediction: a file output must not exist
// (unless overwrite is allowed) nor be a directory, and its directory must exist and be
// writable; a directory output must be a directory or absent, and empty unless overwrite
// is allowed. Throws OutputError naming the first output that cannot be written, or
// UsageError when two outputs are the same path. Creates nothing.
void check_outputs(const std::vector<PlannedOutput>& outputs, Overwrite overwrite);

}  // namespace voiceface
