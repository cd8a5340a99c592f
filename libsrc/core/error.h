#pragma once
// Project exception hierarchy. Bad user input throws InputError (the CLI maps it to exit code 2);
// messages name the file, the dataset path, the dimension and the value (docs/design.md §13).
#include <stdexcept>
#include <string>

namespace snaprom {

// Base of every exception the library throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// The caller's input is wrong (file, option, dimension, value). Exit code 2 in the CLI.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(what) {}
};

// A file cannot be read or written, or its content violates the format. `file` and `path`
// (the dataset path inside an HDF5 file, may be empty) are prefixed to the message.
class FileError : public InputError {
 public:
  FileError(const std::string& file, const std::string& path, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  std::string file_, path_;
};

// An option or configuration value breaks a rule: "<field> = <value>: <rule>".
class OptionError : public InputError {
 public:
  OptionError(const std::string& field, const std::string& value, const std::string& rule);
};

// A numerical method could not produce a usable result (e.g. a singular system where the input
// promised none). Doubtful-but-usable outcomes are warnings in results instead.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& what) : Error(what) {}
};

}  // namespace snaprom
