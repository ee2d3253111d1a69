#pragma once
// The project's exception types. Each failure class maps to one exit code in main
// (docs/cli.md): a library throws the class that says whose fault the failure is, with
// the file name and the problem in the message, and never decides how the program exits.
#include <stdexcept>
#include <string>

namespace voiceface {

// The user's input cannot be used: a missing, unreadable, corrupt or unsupported audio
// file, AU track, model file, style file or background image. Exit code 3.
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// The output cannot be written: the directory is missing or read-only, the disk is full,
// or the target exists and overwriting was not asked for. Exit code 4.
class OutputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A value given on the command line (or in a job description) is out of range or
// malformed, found after parsing, e.g. an odd frame size. Exit code 2.
class UsageError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// "<path>: <problem>", the one form every file-related message takes.
std::string file_message(const std::string& path, const std::string& problem);

// Walks a std::throw_with_nested chain into one line: "outer: inner: innermost".
std::string describe(const std::exception& e);

}  // namespace voiceface
