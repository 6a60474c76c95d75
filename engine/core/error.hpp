// SPDX-License-Identifier: MIT
#pragma once
/// @file The three kinds of failure floe reports.
///
/// * SceneError: the input is wrong (a scene key, a value, a file). The message names the file,
///   the key and what is accepted. The command line exits with code 2.
/// * NumericalError: the run went wrong (PPE not converged, NaN, particle left the domain). The
///   message names the step, the time, the system and the particle or body. Exit code 1.
/// * WriteError: an output file could not be written or closed (disk full, permission, I/O
///   error). The message names the file and the operating system's error; summary.json says
///   "write_failed" when it can still be written. Exit code 1.
///
/// * EnvironmentError: the machine lacks what floe needs (its own executable, /proc). Exit code 2.
///
/// Neither `engine/` nor `systems/` ever calls exit(); only tools/floe decides exit codes.
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace engine {

class SceneError : public std::runtime_error {
 public:
  explicit SceneError(const std::string& what) : std::runtime_error(what) {}
};

class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& what) : std::runtime_error(what) {}
};

class WriteError : public std::runtime_error {
 public:
  WriteError(const std::string& file, const std::string& why)
      : std::runtime_error(fmt::format("{}: {}", file, why)), file_(file) {}
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

/// The machine, not the input or the run: a file floe needs from the system is missing (/proc
/// hidden, its own executable not found). Exit code 2, as an input error: nothing was run.
class EnvironmentError : public std::runtime_error {
 public:
  explicit EnvironmentError(const std::string& what) : std::runtime_error(what) {}
};

template <class... Args>
[[noreturn]] void scene_error(fmt::format_string<Args...> f, Args&&... args) {
  throw SceneError(fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace engine
