#pragma once
// Writing an output file so that readers never see half of it: write to a temporary file
// beside the target, then rename over the target on success. If the writer fails or
// throws, the destructor removes the temporary and the target is left as it was.
#include <filesystem>
#include <string>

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

// Checks that `dir` exists (creating it when `create` is set) and is writable; throws
// OutputError naming it otherwise.
void ensure_writable_directory(const std::filesystem::path& dir, bool create);

}  // namespace voiceface
