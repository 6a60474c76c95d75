// SPDX-License-Identifier: MIT
// The files a run writes: the XDMF index points at HDF5 datasets that exist with the sizes it
// states (what ParaView needs to open the time series), and the CSV/JSON outputs hold the
// declared columns and keys.
#include "engine/core/error.hpp"
#include "engine/io/snapshot_writer.hpp"
#include "engine/io/word_digest.hpp"
#include "engine/io/write_check.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <utility>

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

namespace {
struct Level : engine::Component<double> {
  static constexpr std::string_view kName = "level";
  static constexpr std::string_view kUnits = "m";
  static constexpr bool kOutput = true;
};

/// The values of DIR/snapshots.h5:/GROUP/level.
std::vector<double> level_in(const std::string& dir, const std::string& group) {
  const hid_t file = H5Fopen((dir + "/snapshots.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  const hid_t set = H5Dopen2(file, ("/" + group + "/level").c_str(), H5P_DEFAULT);
  REQUIRE(set >= 0);
  std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(H5Dget_space(set))));
  H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(set);
  H5Fclose(file);
  return values;
}

/// Zeros the object header of DIR/snapshots.h5:/GROUP, as a kill -9 leaves a group whose link
/// reached the disk before its header did (version byte 0: HDF5 cannot read it).
void wipe_header_of(const std::string& dir, const std::string& group) {
  const std::string path = dir + "/snapshots.h5";
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  H5O_info_t info;
  REQUIRE(H5Oget_info_by_name2(file, group.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0);
  H5Fclose(file);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(info.addr));
  const std::string zeros(16, '\0');
  f.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
}
}  // namespace

TEST_CASE("Output.resume_drops_a_snapshot_a_kill_left_half_written_and_keeps_the_ones_the_checkpoint_lists") {
  const std::string dir = floe_test::write_temp("snapshot_resume", "");
  std::filesystem::remove_all(dir);  // each subcase starts afresh
  std::filesystem::create_directories(dir);
  engine::ParticleStore store;
  auto& level = store.declare<Level>();
  store.set_layout({"fluid"}, {4});
  auto fill = [&](double base) {
    for (std::size_t i = 0; i < level.size(); ++i) level[i] = base + 0.1 * static_cast<double>(i);
  };
  engine::StateArchive at;
  {
    engine::SnapshotWriter w(dir);
    fill(1.0), w.write(store, 0.0, 0);
    fill(2.0), w.write(store, 0.01, 10);
    engine::StateSection out(at, "snapshots/");
    w.save(out);                         // the checkpoint: two snapshots
    fill(3.0), w.write(store, 0.02, 20);  // written after it; the kill comes while it is on its way
    w.close();
  }
  const std::string group_written_after = "snapshot_000002";
  const engine::StateSection in(std::as_const(at), "snapshots/");

  SUBCASE("its header never reached the disk: the file is rebuilt from the listed snapshots") {
    wipe_header_of(dir, group_written_after);
    {  // the condition: HDF5 cannot unlink the group in place
      const std::string copy = dir + "/copy.h5";
      std::filesystem::copy_file(dir + "/snapshots.h5", copy);
      engine::set_hdf5_error_printing(false);
      const hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      REQUIRE(file >= 0);
      CHECK(H5Lexists(file, group_written_after.c_str(), H5P_DEFAULT) > 0);
      CHECK(H5Ldelete(file, group_written_after.c_str(), H5P_DEFAULT) < 0);
      H5Fclose(file);
      std::filesystem::remove(copy);
    }
    engine::SnapshotWriter w(dir, in);
    CHECK(w.count() == 2);
    fill(4.0), w.write(store, 0.02, 20);
    w.close();
    CHECK(level_in(dir, "snapshot_000000") == std::vector<double>{1.0, 1.1, 1.2, 1.3});
    CHECK(level_in(dir, "snapshot_000001") == std::vector<double>{2.0, 2.1, 2.2, 2.3});
    CHECK(level_in(dir, group_written_after) == std::vector<double>{4.0, 4.1, 4.2, 4.3});
    CHECK_FALSE(std::filesystem::exists(dir + "/snapshots.h5.rebuild.tmp"));
    CHECK(slurp(dir + "/snapshots.xmf").find("snapshot_000002") != std::string::npos);
  }
  SUBCASE("written whole: it is unlinked in place") {
    engine::SnapshotWriter w(dir, in);
    CHECK(w.count() == 2);
    fill(4.0), w.write(store, 0.02, 20);
    w.close();
    CHECK(level_in(dir, "snapshot_000001") == std::vector<double>{2.0, 2.1, 2.2, 2.3});
    CHECK(level_in(dir, group_written_after) == std::vector<double>{4.0, 4.1, 4.2, 4.3});
  }
  SUBCASE("a snapshot the checkpoint lists is damaged: refused naming the file and the group") {
    wipe_header_of(dir, "snapshot_000001");
    engine::set_hdf5_error_printing(false);
    try {
      engine::SnapshotWriter w(dir, in);
      FAIL("resumed on a damaged snapshot");
    } catch (const engine::CheckpointError& e) {
      const std::string what = e.what();
      CHECK(what.find("snapshots.h5") != std::string::npos);
      CHECK(what.find("snapshot_000001") != std::string::npos);
    }
  }
  engine::set_hdf5_error_printing(true);
}

TEST_CASE("Output.checkpoint_digest_sees_every_flipped_bit_and_not_how_the_bytes_were_split") {
  // The checkpoint's digest must find a single flipped bit anywhere (a damaged file) and a lost
  // tail, whatever the position: in a full 32-byte block, in the held tail, in the last word of
  // a lane. And the CSV-style streaming use gives the same digest as one call.
  std::vector<unsigned char> bytes(1000 + 13);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<unsigned char>((i * 2654435761u) >> 13);
  auto digest = [](const std::vector<unsigned char>& b, std::size_t size) {
    engine::WordDigest d;
    d.add(b.data(), size);
    return d.value();
  };
  const std::uint64_t whole = digest(bytes, bytes.size());
  std::set<std::uint64_t> seen{whole};
  for (std::size_t i = 0; i < bytes.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      auto flipped = bytes;
      flipped[i] ^= static_cast<unsigned char>(1u << bit);
      seen.insert(digest(flipped, flipped.size()));
    }
  CHECK(seen.size() == 1 + 8 * bytes.size());  // every flip gives its own digest
  for (std::size_t cut = 1; cut <= 40; ++cut) CHECK(digest(bytes, bytes.size() - cut) != whole);
  engine::WordDigest pieces;
  for (std::size_t at = 0, n = 1; at < bytes.size(); n = n % 37 + 1) {
    const std::size_t take = std::min(n, bytes.size() - at);
    pieces.add(bytes.data() + at, take);
    at += take;
  }
  CHECK(pieces.value() == whole);
}
