// SPDX-License-Identifier: MIT
#pragma once
/// @file Messages to the terminal that never stop a run: a closed or full stdout/stderr
/// (`2>&-`, `>/dev/full`) loses the message, not the run or its files (fmt::print throws there).
#include <fmt/format.h>

#include <cstdio>

namespace engine {

template <class... Args>
void print_to(std::FILE* f, fmt::format_string<Args...> format, Args&&... args) noexcept {
  try {
    const std::string text = fmt::format(format, std::forward<Args>(args)...);
    if (std::fwrite(text.data(), 1, text.size(), f) == text.size()) std::fflush(f);
    std::clearerr(f);
  } catch (...) {  // a message that cannot be formatted or written is dropped
  }
}
template <class... Args>
void print_stderr(fmt::format_string<Args...> format, Args&&... args) noexcept {
  print_to(stderr, format, std::forward<Args>(args)...);
}
template <class... Args>
void print_stdout(fmt::format_string<Args...> format, Args&&... args) noexcept {
  print_to(stdout, format, std::forward<Args>(args)...);
}

}  // namespace engine
