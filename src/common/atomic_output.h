#pragma once
// Writing an output file so that readers never see half of it: write to a temporary file
// beside the target, then rename over the target on success. If the writer fails or
// throws, the destructor removes the temporary and the target is left as it was.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace voiceface {

enum class Overwrite { refuse, allow };

class AtomicOutput {
public:
  // Throws OutputError if the target exists (a symbolic link counts, even a dangling one)
  // and `overwrite` is refuse, or if its directory does not exist or is not writable
  // (checked now, before any long work starts).
  explicit AtomicOutput(std::filesystem::path target, Overwrite overwrite = Overwrite::refuse);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Where to write: "<dir>/.<name>.<random>.part<ext>", keeping the extension so that
  // libraries that pick a format by extension still do.
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }

  // Writes `size` bytes to the temporary file, checking every write and the close, so
  // that a full disk is an OutputError naming the target, never a short file.
  void write_temp(const void* data, std::size_t size);

  // Moves the temporary onto the target (move_into_place). Throws OutputError if that
  // fails, and, with Overwrite::refuse, if the target appeared while the work ran.
  void commit();

private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  Overwrite overwrite_;
  bool committed_ = false;
};

// A text (or any stream-written) file written through AtomicOutput: `write` fills the
// stream, then the file is closed, checked and renamed into place. OutputError naming
// `path` when it cannot be created or written (disk full); nothing is left behind.
void write_file_atomically(const std::filesystem::path& path, Overwrite overwrite,
                           const std::function<void(std::ostream&)>& write);

// Renames `from` to `to`. With Overwrite::refuse it never replaces anything at `to`
// (renameat2's RENAME_NOREPLACE, or link + unlink where the file system lacks it): an
// existing `to` is an OutputError "to: already exists (pass --overwrite to replace it)",
// and `from` is left where it was. Any other failure is an OutputError naming `to`.
void move_into_place(const std::filesystem::path& from, const std::filesystem::path& to, Overwrite overwrite);

// True when something, even a dangling symbolic link, has this name.
bool name_taken(const std::filesystem::path& path);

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

// Refuses an output that is one of `inputs` (the same file by any path), even with
// --overwrite: the work would replace what it reads from. OutputError "OUTPUT: is also an
// input of this command (INPUT); write the output elsewhere". Empty inputs are ignored.
void check_outputs_are_not_inputs(const std::vector<PlannedOutput>& outputs,
                                  const std::vector<std::filesystem::path>& inputs);

}  // namespace voiceface
