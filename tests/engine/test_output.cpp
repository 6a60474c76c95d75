// SPDX-License-Identifier: MIT
// The files a run writes: the XDMF index points at HDF5 datasets that exist with the sizes it
// states (what ParaView needs to open the time series), and the CSV/JSON outputs hold the
// declared columns and keys.
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("Output.xdmf_points_at_hdf5_datasets_of_the_stated_size") {
  const std::string out = floe_test::write_temp("output_run", "");
  std::filesystem::remove(out);
  auto sim = floe_test::load_scene("hydrostatic_2d.toml", {"end_time=0.05", "output.every=0.01"});
  engine::RunOptions opt;
  opt.out_dir = out;
  const auto r = sim->run(opt);
  CHECK(r.status == engine::RunStatus::Done);

  const std::string xmf = slurp(out + "/snapshots.xmf");
  const std::regex item(R"(Dimensions="(\d+)( 3)?"[^>]*>snapshots\.h5:/([a-z_0-9]+)/([a-z_]+)<)");
  hid_t file = H5Fopen((out + "/snapshots.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  int items = 0;
  std::set<std::string> groups, fields;
  for (auto it = std::sregex_iterator(xmf.begin(), xmf.end(), item); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    std::string path("/");  // built piecewise: GCC 12 gives a false -Wrestrict on "/" + string
    path += m[3].str();
    path += "/";
    path += m[4].str();
    groups.insert(m[3].str());
    fields.insert(m[4].str());
    hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    REQUIRE_MESSAGE(set >= 0, path);
    hid_t space = H5Dget_space(set);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    CHECK(dims[0] == std::stoul(m[1].str()));
    CHECK(rank == (m[2].matched ? 2 : 1));
    H5Sclose(space);
    H5Dclose(set);
    ++items;
  }
  H5Fclose(file);
  CHECK(groups.size() == 6);  // t = 0 and five outputs
  for (const char* f : {"position", "velocity", "pressure", "kind", "body", "free_surface", "number_density"})
    CHECK_MESSAGE(fields.count(f) == 1, f);
  CHECK(items > 30);

  const std::string diag = slurp(out + "/diagnostics.csv");
  for (const char* c : {"t", "dt", "ppe_iterations", "ppe_residual", "fluid_count", "kinetic_energy", "mean_pnd_error"})
    CHECK_MESSAGE(diag.substr(0, diag.find('\n')).find(c) != std::string::npos, c);
  const std::string obs = slurp(out + "/observables.csv");
  CHECK(obs.rfind("t,p_bed_Pa,volume_error,volume_error_abs,level_m\n", 0) == 0);
  const std::string summary = slurp(out + "/summary.json");
  for (const char* k : {"\"scene\"", "\"dimension\"", "\"particles\"", "\"steps\"", "\"simulated_time_s\"", "\"wall_time_s\"",
                        "\"threads\"", "\"particle_steps_per_s\"", "\"systems\"", "\"observables\"", "\"p_bed_Pa\""})
    CHECK_MESSAGE(summary.find(k) != std::string::npos, k);
}
