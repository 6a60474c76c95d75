// SPDX-License-Identifier: MIT
/// @file libFuzzer target over the scene loader and the --set parser.
///
/// An input is a scene file's text, optionally followed by a line `#--set` and one KEY=VALUE
/// override per line after it (what `floe check FILE --set A --set B` would get). The whole
/// load runs: TOML parsing, the overrides, every engine key, the particle build, every system's
/// constructor, the unknown-key check and the graph. A refusal (engine::SceneError) is the
/// loader doing its job; anything else escaping — another exception, a crash, a sanitizer
/// report, a leak, a hang — is a finding. tests/fuzz/README.md says how to run it.
#include "engine/run/simulation.hpp"
#include "tests/fuzz/fuzz_registry.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace {

using floe_fuzz::registry;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text = input;
  std::vector<std::string> overrides;
  constexpr std::string_view kMarker = "\n#--set\n";
  if (const auto at = input.find(kMarker); at != std::string::npos) {
    text = input.substr(0, at);
    std::size_t from = at + kMarker.size();
    while (from <= input.size()) {
      const auto end = std::min(input.find('\n', from), input.size());
      overrides.push_back(input.substr(from, end - from));
      from = end + 1;
    }
  }
  engine::LoadOptions load;
  // 64 MB of particles (~32k) at most: a scene that would build for seconds is refused by the
  // resource estimate, as a too-large scene is on a user's machine, and the fuzzer keeps its pace.
  load.memory_limit_bytes = 64e6;
  try {
    auto sim = engine::Simulation::from_string(text, "fuzz.toml", overrides, registry(), load);
    (void)sim->describe();
    (void)sim->keys();
  } catch (const engine::SceneError&) {
    // refused with a message: the expected outcome for most inputs
  }
  return 0;
}
