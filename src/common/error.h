#pragma once
// The project's exception types. Each failure class maps to one exit code in main
// (docs/cli.md): a library throws the class that says whose fault the failure is, with
// the file name and the problem in the message, and never decides how the program exits.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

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

// A value from a file, for a message: the text when it is at most `max_chars` long,
// otherwise its start and its length (7777777777... (1000000 characters)), so that a
// hostile file cannot make a message a megabyte long. quoted_excerpt puts the text in
// single quotes ('7777777777...' (1000000 characters)).
std::string excerpt(std::string_view text, std::size_t max_chars = 40);
std::string quoted_excerpt(std::string_view text, std::size_t max_chars = 40);

// Walks a std::throw_with_nested chain into one line: "outer: inner: innermost".
std::string describe(const std::exception& e);

}  // namespace voiceface
