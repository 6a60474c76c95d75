// SPDX-License-Identifier: MIT
#include "tests/support/scene_runner.hpp"

#include "engine/io/summary_reader.hpp"
#include "systems/register_builtin.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>

namespace floe_test {

const engine::SystemRegistry& registry() {
  static const engine::SystemRegistry r = [] {
    engine::SystemRegistry x;
    systems::register_builtin(x);
    return x;
  }();
  return r;
}

std::unique_ptr<engine::Simulation> load_scene(const std::string& name, const std::vector<std::string>& overrides) {
  return std::make_unique<engine::Simulation>(std::string(FLOE_SOURCE_DIR) + "/scenes/" + name, overrides, registry());
}

std::unique_ptr<engine::Simulation> load_text(const std::string& text, const std::vector<std::string>& overrides) {
  return engine::Simulation::from_string(text, "test.toml", overrides, registry());
}

std::string fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(write_temp(name + ".keep", "")).parent_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + cmd);
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) out += buf.data();
  pclose(p);
  return out;
}

Command run_floe(const std::string& args) {
  Command c;
  const std::string cmd = std::string(FLOE_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + cmd);
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) c.output += buf.data();
  const int status = pclose(p);
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return c;
}

std::string write_temp(const std::string& filename, const std::string& text) {
  static const std::filesystem::path dir = [] {
    // The pid and the clock: a folder a test process of an earlier run left (a pid reused on
    // another day) is never mistaken for this one's.
    auto d = std::filesystem::temp_directory_path() /
             ("floe_test_" + std::to_string(::getpid()) + "_" +
              std::to_string(std::chrono::system_clock::now().time_since_epoch().count() % 1000000007));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto path = dir / filename;
  std::ofstream(path) << text;
  return path.string();
}

std::size_t load_slot(std::string_view name) {
  const auto& loads = registry().body_loads();
  for (std::size_t k = 0; k < loads.size(); ++k)
    if (loads[k].name == name) return k;
  throw std::logic_error("no body load '" + std::string(name) + "' is registered");
}

std::map<std::string, double> summary_observables(const std::string& run_dir) {
  std::map<std::string, double> out;
  for (const auto& [name, value] : engine::read_run_summary(run_dir + "/summary.json").observables) out[name] = value;
  return out;
}

std::vector<std::vector<double>> read_columns(const std::string& path, const std::vector<std::string>& columns) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::vector<double>> out(columns.size());
  std::vector<int> index;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (header.empty()) {
      header = cells;
      for (const auto& want : columns) {
        int k = -1;
        for (std::size_t i = 0; i < header.size(); ++i)
          if (header[i] == want) k = static_cast<int>(i);
        if (k < 0) throw std::runtime_error(path + ": no column " + want);
        index.push_back(k);
      }
      continue;
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const auto& cell = cells.at(static_cast<std::size_t>(index[c]));
      if (cell.empty()) continue;
      out[c].push_back(std::stod(cell));
    }
  }
  return out;
}

}  // namespace floe_test

namespace floe_test {

Series run_and_observe(engine::Simulation& sim, double every) {
  Series s;
  auto& clock = sim.resources().get<engine::Clock>();
  double next = every;
  while (clock.time < clock.end_time - 1e-12) {
    sim.step();
    if (clock.time >= next - 1e-12) {
      sim.observe();
      s.t.push_back(clock.time);
      for (const auto& [n, v] : sim.resources().get<engine::Observables>().values) s.values[n].push_back(v);
      while (next <= clock.time + 1e-12) next += every;
    }
  }
  return s;
}

}  // namespace floe_test
