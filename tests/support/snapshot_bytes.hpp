// SPDX-License-Identifier: MIT
#pragma once
// The contents of a snapshot file as the resume tests compare them: the bytes of every dataset of
// every snapshot group, group by group. Not the file's own bytes: a resumed run deletes the
// groups written after its checkpoint and writes them again, so the HDF5 layout differs.
#include <hdf5.h>

#include <cstdio>
#include <string>
#include <vector>

namespace floe_test {

/// One string per snapshot group of FILE (snapshots.h5 or snapshots.rank<r>.h5), each the names
/// and bytes of its datasets; empty if the file cannot be opened.
inline std::vector<std::string> snapshot_datasets(const std::string& file) {
  std::vector<std::string> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  for (int g = 0;; ++g) {
    char name[32];
    std::snprintf(name, sizeof(name), "snapshot_%06d", g);
    if (H5Lexists(f, name, H5P_DEFAULT) <= 0) break;
    const hid_t group = H5Gopen2(f, name, H5P_DEFAULT);
    std::string bytes;
    hsize_t n = 0;
    H5Gget_num_objs(group, &n);
    for (hsize_t i = 0; i < n; ++i) {
      char set_name[256];
      H5Gget_objname_by_idx(group, i, set_name, sizeof(set_name));
      const hid_t set = H5Dopen2(group, set_name, H5P_DEFAULT);
      const hid_t type = H5Dget_type(set), space = H5Dget_space(set);
      std::string data(H5Tget_size(type) * static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)), '\0');
      if (!data.empty()) H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
      bytes += std::string(set_name) + ":" + data;
      H5Sclose(space), H5Tclose(type), H5Dclose(set);
    }
    H5Gclose(group);
    out.push_back(bytes);
  }
  H5Fclose(f);
  return out;
}

}  // namespace floe_test
