// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "engine/io/snapshot_writer.hpp"

#include "engine/io/output_manifest.hpp"

#include "engine/core/error.hpp"
#include "engine/io/write_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>

namespace engine {

std::string SnapshotWriter::h5_name(int rank) const {
  return comm_->ranks() > 1 ? fmt::format("snapshots.rank{:03d}.h5", rank) : std::string("snapshots.h5");
}

SnapshotWriter::SnapshotWriter(const std::string& dir, const Communicator& comm) : comm_(&comm), dir_(dir) {
  h5_name_ = h5_name(comm.rank());
  path_ = dir_ + "/" + h5_name_;
  record_output(path_), record_output(path_ + ".rebuild.tmp");
  if (comm.rank() == 0) record_output(dir_ + "/snapshots.xmf"), record_output(dir_ + "/snapshots.xmf.tmp");
  probe_writable(path_);
  errno = 0;
  file_ = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  check_hdf5(file_, path_, "creating the file");
}

void SnapshotWriter::save(StateSection& out) const {
  std::vector<double> times;
  std::vector<std::size_t> sizes;
  std::vector<std::string> fields;
  for (const auto& f : frames_) {
    times.push_back(f.time), sizes.push_back(f.n);
    std::string list;
    for (const auto& [name, type] : f.fields) list += fmt::format("{}{}={}", list.empty() ? "" : ";", name, static_cast<int>(type));
    fields.push_back(list);
  }
  out.put_vector("times", times), out.put_vector("sizes", sizes), out.put_strings("fields", fields);
  if (comm_->ranks() > 1) {  // each frame's pieces, for the index rank 0 writes
    std::vector<std::size_t> per_rank;
    for (const auto& f : frames_) per_rank.insert(per_rank.end(), f.per_rank.begin(), f.per_rank.end());
    out.put_vector("per_rank", per_rank);
  }
}

namespace {

/// The run's HDF5 file opened again on resume (H5F_ACC_RDONLY or H5F_ACC_RDWR).
hid_t open_to_continue(const std::string& path, unsigned flags) {
  const hid_t file = H5Fopen(path.c_str(), flags, H5P_DEFAULT);
  if (file < 0) throw CheckpointError(fmt::format("{}: cannot be opened to continue it (missing or damaged)", path));
  return file;
}

/// Every link name in the root group, or nothing and false when the group cannot be iterated.
bool root_links(hid_t file, std::vector<std::string>& names) {
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  return H5Literate(file, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names) >= 0;
}

}  // namespace

SnapshotWriter::SnapshotWriter(const std::string& dir, const StateSection& at, const Communicator& comm)
    : comm_(&comm), dir_(dir) {
  h5_name_ = h5_name(comm.rank());
  path_ = dir_ + "/" + h5_name_;
  std::vector<double> times;
  std::vector<std::size_t> sizes;
  at.get_vector("times", times), at.get_vector("sizes", sizes);
  const auto fields = at.get_strings("fields");
  if (sizes.size() != times.size() || fields.size() != times.size())
    throw CheckpointError("its snapshot list is inconsistent (damaged)");
  for (std::size_t i = 0; i < times.size(); ++i) {
    Frame f{fmt::format("snapshot_{:06d}", i), times[i], sizes[i], {}};
    std::size_t start = 0;
    const std::string& list = fields[i];
    while (start < list.size()) {
      std::size_t end = list.find(';', start);
      if (end == std::string::npos) end = list.size();
      const std::string item = list.substr(start, end - start);
      const auto eq = item.find('=');
      if (eq == std::string::npos) throw CheckpointError("its snapshot fields are damaged");
      f.fields.push_back({item.substr(0, eq), static_cast<ColumnType>(std::stoi(item.substr(eq + 1)))});
      start = end + 1;
    }
    frames_.push_back(std::move(f));
  }
  if (comm.ranks() > 1) {
    std::vector<std::size_t> per_rank;
    at.get_vector("per_rank", per_rank);
    const auto P = static_cast<std::size_t>(comm.ranks());
    if (per_rank.size() != frames_.size() * P) throw CheckpointError("its snapshot pieces per rank are inconsistent (damaged)");
    for (std::size_t i = 0; i < frames_.size(); ++i)
      frames_[i].per_rank.assign(per_rank.begin() + static_cast<std::ptrdiff_t>(i * P),
                                 per_rank.begin() + static_cast<std::ptrdiff_t>((i + 1) * P));
  }
  // Snapshots written after the checkpoint go; the resumed run writes them again. A kill -9
  // in the middle of one leaves what HDF5 had put on disk of it: its link in the root group can
  // be there while its object header is not, and such a group cannot be unlinked in place (the
  // unlink reads the header). Then the file is rebuilt from the snapshots the checkpoint lists,
  // which were flushed whole before it was written.
  const std::vector<std::string> later = groups_after_the_checkpoint();
  if (!later.empty() && !remove_in_place(later)) rebuild_from_listed_frames();
  if (file_ < 0) file_ = open_to_continue(path_, H5F_ACC_RDWR);
  errno = 0;
  check_hdf5(H5Fflush(file_, H5F_SCOPE_GLOBAL), path_, "flushing");
  write_xdmf();
}

std::vector<std::string> SnapshotWriter::groups_after_the_checkpoint() const {
  const hid_t file = open_to_continue(path_, H5F_ACC_RDONLY);
  std::vector<std::string> names;
  const bool listed = root_links(file, names);
  for (const auto& f : frames_) {
    H5O_info_t info;  // reads the group's object header, not only its link
    if (H5Lexists(file, f.group.c_str(), H5P_DEFAULT) <= 0 ||
        H5Oget_info_by_name2(file, f.group.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
      H5Fclose(file);
      throw CheckpointError(fmt::format("{}: has no readable group {}, which the checkpoint lists (missing or damaged)", path_, f.group));
    }
  }
  H5Fclose(file);
  if (!listed)  // the links cannot all be read: count on the rebuild to find what the checkpoint lists
    return {std::string()};
  std::vector<std::string> later;
  for (const auto& name : names)
    if (std::none_of(frames_.begin(), frames_.end(), [&](const Frame& f) { return f.group == name; })) later.push_back(name);
  return later;
}

bool SnapshotWriter::remove_in_place(const std::vector<std::string>& later) {
  const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  bool readable = file >= 0;
  for (const auto& name : later) {
    H5O_info_t info;
    readable = readable && !name.empty() && H5Oget_info_by_name2(file, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0;
  }
  if (file >= 0) H5Fclose(file);
  if (!readable) return false;
  file_ = open_to_continue(path_, H5F_ACC_RDWR);
  for (const auto& name : later)
    if (H5Ldelete(file_, name.c_str(), H5P_DEFAULT) < 0) {
      H5Fclose(file_);
      file_ = -1;
      return false;
    }
  return true;
}

void SnapshotWriter::rebuild_from_listed_frames() {
  const std::string tmp = path_ + ".rebuild.tmp";
  const hid_t from = open_to_continue(path_, H5F_ACC_RDONLY);
  errno = 0;
  const hid_t to = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (to < 0) H5Fclose(from);
  check_hdf5(to, tmp, "creating the file");
  for (const auto& f : frames_)
    if (H5Ocopy(from, f.group.c_str(), to, f.group.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) {
      H5Fclose(from), H5Fclose(to), std::remove(tmp.c_str());
      throw CheckpointError(fmt::format("{}: the snapshot {}, which the checkpoint lists, cannot be copied out of it (damaged)",
                                        path_, f.group));
    }
  H5Fclose(from);
  errno = 0;
  const herr_t closed = H5Fclose(to);
  if (closed < 0) std::remove(tmp.c_str());
  check_hdf5(closed, tmp, "closing");
  errno = 0;
  check_write(std::rename(tmp.c_str(), path_.c_str()) == 0, path_, "replacing it by its rebuilt copy");
  engine::print_stderr(
             "floe: note: {}: a snapshot written after the checkpoint was left half-written (the run was killed while writing "
             "it); the file was rebuilt from the {} snapshot(s) the checkpoint lists\n",
             path_, frames_.size());
}

SnapshotWriter::~SnapshotWriter() {
  if (file_ >= 0) H5Fclose(file_);  // close() reports errors; a destructor during unwinding cannot
}

void SnapshotWriter::close() {
  if (file_ < 0) return;
  errno = 0;
  const herr_t r = H5Fclose(file_);
  file_ = -1;
  check_hdf5(r, path_, "closing");
}

namespace {

/// A fixed-length string attribute on an HDF5 object; returns H5Awrite's status.
herr_t write_string_attribute(hid_t object, const char* name, const std::string& value) {
  hid_t aspace = H5Screate(H5S_SCALAR);
  hid_t str = H5Tcopy(H5T_C_S1);
  H5Tset_size(str, value.size() + 1);
  hid_t attr = H5Acreate2(object, name, str, aspace, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t ok = attr >= 0 ? H5Awrite(attr, str, value.c_str()) : -1;
  if (attr >= 0) H5Aclose(attr);
  H5Tclose(str);
  H5Sclose(aspace);
  return ok;
}

void write_dataset(const std::string& file, hid_t group, const std::string& name, hid_t type, int rank, const hsize_t* dims,
                   const void* data, const std::string& units) {
  errno = 0;
  hid_t space = H5Screate_simple(rank, dims, nullptr);
  hid_t set = H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) H5Sclose(space);
  check_hdf5(set, file, "creating a dataset");
  herr_t ok = dims[0] > 0 ? H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
  const herr_t attr_ok = write_string_attribute(set, "units", units);
  const herr_t closed = H5Dclose(set);
  H5Sclose(space);
  check_hdf5(ok < 0 ? ok : (attr_ok < 0 ? attr_ok : closed), file, "writing a dataset");
}

}  // namespace

void SnapshotWriter::write(const ParticleStore& store, double time, long step) {
  const std::string group_name = fmt::format("snapshot_{:06d}", frames_.size());
  errno = 0;
  hid_t group = H5Gcreate2(file_, group_name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check_hdf5(group, path_, "creating a snapshot group");
  // The owned particles: all of them on one process; on several ranks the ghosts (copies of
  // other ranks' particles) are left out, each particle is in its owner's file.
  std::vector<Index> owned;
  const bool ghosts = store.ghost_count() > 0;
  if (ghosts)
    for (std::size_t k = 0; k < store.kind_count(); ++k)
      for (Index i = store.owned_range(k).begin; i < store.owned_range(k).end; ++i) owned.push_back(i);
  const hsize_t n = ghosts ? owned.size() : store.size();
  Frame frame{group_name, time, as_size(n), {}};
  for (const auto& [name, col] : store.columns()) {
    if (!col->output || col->type == ColumnType::Other) continue;
    frame.fields.push_back({name, col->type});
    const hsize_t dims[2] = {n, 3};
    const void* data = col->data();
    if (ghosts) {
      buffer_.resize(owned.size() * col->value_size());
      col->pack(owned, buffer_.data(), col->value_size(), 0);
      data = buffer_.data();
    }
    switch (col->type) {
      case ColumnType::Float64: write_dataset(path_, group, name, H5T_NATIVE_DOUBLE, 1, dims, data, col->units); break;
      case ColumnType::Vector3: write_dataset(path_, group, name, H5T_NATIVE_DOUBLE, 2, dims, data, col->units); break;
      case ColumnType::Int32: write_dataset(path_, group, name, H5T_NATIVE_INT32, 1, dims, data, col->units); break;
      case ColumnType::UInt8: write_dataset(path_, group, name, H5T_NATIVE_UINT8, 1, dims, data, col->units); break;
      case ColumnType::Other: break;
    }
  }
  if (comm_->ranks() > 1) {
    const double mine = static_cast<double>(n);
    for (double c : comm_->gather(std::span<const double>(&mine, 1))) frame.per_rank.push_back(static_cast<std::size_t>(c));
  }
  for (const auto& [aname, value] : {std::pair<const char*, double>{"time", time}, {"step", static_cast<double>(step)}}) {
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = H5Acreate2(group, aname, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t ok = attr >= 0 ? H5Awrite(attr, H5T_NATIVE_DOUBLE, &value) : -1;
    if (attr >= 0) H5Aclose(attr);
    H5Sclose(space);
    check_hdf5(ok, path_, "writing a snapshot's time");
  }
  // The kind numbers' names ("fluid;wall;..."): the kinds are the systems' own, so a reader
  // of the file cannot know them otherwise.
  std::string kinds;
  for (std::size_t k = 0; k < store.kind_count(); ++k) kinds += (k ? ";" : "") + store.kind_name(k);
  check_hdf5(write_string_attribute(group, "kind_names", kinds), path_, "writing a snapshot's kind names");
  check_hdf5(H5Gclose(group), path_, "closing a snapshot group");
  errno = 0;
  check_hdf5(H5Fflush(file_, H5F_SCOPE_GLOBAL), path_, "flushing");
  frames_.push_back(std::move(frame));
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  if (comm_->rank() != 0) return;  // one index for all ranks' files
  const std::string path = dir_ + "/snapshots.xmf", tmp = path + ".tmp";
  {
    std::ofstream x(tmp);
    x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
         "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& f : frames_) {
      // One piece: the particles of one file (the run's, or one rank's), at this frame.
      auto piece = [&](const std::string& grid, const std::string& file, std::size_t count, const std::string& in, bool timed) {
        auto item = [&](const std::string& name, const std::string& dims, const char* type, int precision) {
          return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:/{}/{}</DataItem>",
                             dims, type, precision, file, f.group, name);
        };
        const std::string n1 = fmt::format("{}", count), n3 = fmt::format("{} 3", count);
        x << fmt::format("{}<Grid Name=\"{}\" GridType=\"Uniform\">\n", in, grid);
        if (timed) x << fmt::format("{} <Time Value=\"{:.9g}\"/>\n", in, f.time);
        x << fmt::format("{} <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n", in, count);
        x << fmt::format("{} <Geometry GeometryType=\"XYZ\">{}</Geometry>\n", in, item("position", n3, "Float", 8));
        for (const auto& [name, type] : f.fields) {
          if (name == "position") continue;
          std::string data;
          switch (type) {
            case ColumnType::Float64: data = item(name, n1, "Float", 8); break;
            case ColumnType::Vector3: data = item(name, n3, "Float", 8); break;
            case ColumnType::Int32: data = item(name, n1, "Int", 4); break;
            case ColumnType::UInt8: data = item(name, n1, "UChar", 1); break;
            case ColumnType::Other: continue;
          }
          x << fmt::format("{} <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">{}</Attribute>\n", in, name,
                           type == ColumnType::Vector3 ? "Vector" : "Scalar", data);
        }
        x << in << "</Grid>\n";
      };
      if (f.per_rank.empty()) {
        piece(f.group, h5_name_, f.n, "   ", true);
        continue;
      }
      // Several ranks: the frame is the spatial collection of the ranks' pieces.
      x << fmt::format("   <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n    <Time Value=\"{:.9g}\"/>\n",
                       f.group, f.time);
      for (std::size_t r = 0; r < f.per_rank.size(); ++r)
        piece(fmt::format("{}_rank{:03d}", f.group, r), h5_name(static_cast<int>(r)), f.per_rank[r], "    ", false);
      x << "   </Grid>\n";
    }
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    errno = 0;
    x.close();
    check_write(static_cast<bool>(x), tmp, "writing the XDMF index");
  }
  // Replaced whole (written beside it, then renamed): the index is never half written.
  errno = 0;
  check_write(std::rename(tmp.c_str(), path.c_str()) == 0, path, "replacing the XDMF index");
}

}  // namespace engine
