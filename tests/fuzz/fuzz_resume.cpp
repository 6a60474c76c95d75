// SPDX-License-Identifier: MIT
/// @file libFuzzer target over `floe resume`: a run folder with one of its files damaged.
///
/// Once per process a small run (a 2D tank at l0 = 2 cm, checkpoints every 5 ms) is written to
/// a template folder. Each input then damages a copy of it and resumes that copy: the input's
/// first byte picks what it replaces, the rest is the new content:
///   0 checkpoint.h5 (the whole file)        3 .floe.files (the list of the run's files)
///   1 diagnostics.csv                        4 the first 512 bytes of checkpoint.h5 (its header)
///   2 observables.csv                        5 the bytes of checkpoint.h5 after its header
/// The resume must refuse cleanly (engine::CheckpointError or SceneError: exit 2 in floe, the
/// folder untouched) or continue the run to its end. Any other exception, a crash, a sanitizer
/// report, a leak or a hang is a finding. tests/fuzz/README.md says how to run it.
#include "engine/run/simulation.hpp"
#include "tests/fuzz/fuzz_registry.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

using floe_fuzz::registry;

constexpr const char* kScene = R"(format = 1
dimension = 2
spacing = 0.02
end_time = 0.02
gravity = [0.0, -9.81]
[domain]
min = [-0.1, -0.1]
max = [0.3, 0.4]
[time]
max_velocity = 2.0
[[tank]]
min = [0.0, 0.0]
max = [0.2, 0.3]
[[fluid_block]]
min = [0.0, 0.0]
max = [0.2, 0.12]
[output]
every = 0.005
checkpoint_every = 0.005
[[observable]]
type = "volume_error"
name = "volume_error"
)";

const fs::path& base() {
  static const fs::path dir = fs::temp_directory_path() / ("floe_fuzz_resume_" + std::to_string(::getpid()));
  return dir;
}

/// The folder of a whole run stopped at t = 0.01 s, written once.
const fs::path& template_run() {
  static const fs::path dir = [] {
    const fs::path d = base() / "template";
    fs::remove_all(d);
    auto sim = engine::Simulation::from_string(kScene, "fuzz_resume.toml", {"end_time=0.01"}, registry(), {});
    engine::RunOptions opt;
    opt.out_dir = d.string();
    sim->run(opt);
    return d;
  }();
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const fs::path& from = template_run();
  const fs::path work = base() / "work";
  fs::remove_all(work);
  fs::copy(from, work, fs::copy_options::recursive);
  const std::string content(reinterpret_cast<const char*>(data) + 1, size - 1);
  const char* names[] = {"checkpoint.h5", "diagnostics.csv", "observables.csv", ".floe.files"};
  const int mode = data[0] % 6;
  std::string bytes = content;
  const fs::path target = work / names[mode <= 3 ? mode : 0];
  if (mode == 4 || mode == 5) {
    const std::string good = read(target);
    bytes = mode == 4 ? content.substr(0, 512) + good.substr(std::min<std::size_t>(512, good.size()))
                      : good.substr(0, 512) + content;
  }
  std::ofstream(target, std::ios::binary | std::ios::trunc) << bytes;
  try {
    engine::ResumeOptions ro;
    ro.end_time = 0.015;
    auto sim = engine::Simulation::resume(work.string(), registry(), ro);
    engine::RunOptions opt;
    opt.out_dir = work.string();
    sim->run(opt);
  } catch (const engine::CheckpointError&) {
    // refused with a message: the expected outcome for most inputs
  } catch (const engine::SceneError&) {
  }
  return 0;
}
