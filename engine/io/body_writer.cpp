// SPDX-License-Identifier: MIT
#include "engine/io/body_writer.hpp"

#include "engine/core/error.hpp"
#include "engine/io/output_manifest.hpp"
#include "engine/io/write_check.hpp"

#include <fmt/format.h>

#include <array>
#include <cerrno>

namespace engine {

namespace {
constexpr std::size_t kMotionNumbers = 15;  // t, body, x..wz: every motion column but `label`
}

std::vector<std::string> BodyWriter::columns(const BodyStore& bodies) {
  std::vector<std::string> c{"t", "body", "label", "x", "y", "z", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz"};
  for (const auto& ch : bodies.channels)
    for (const char* axis : {"x", "y", "z"}) c.push_back(ch.column + axis);
  return c;
}

BodyWriter::BodyWriter(const std::string& dir, const BodyStore& bodies) {
  csv_path_ = dir + "/bodies.csv", h5_path_ = dir + "/bodies.h5";
  record_output(csv_path_), record_output(h5_path_);
  errno = 0;
  csv_ = std::fopen(csv_path_.c_str(), "w");
  check_write(csv_ != nullptr, csv_path_, "opening for writing");
  const auto c = columns(bodies);
  width_ = c.size() - 1;
  std::string header;
  for (std::size_t i = 0; i < c.size(); ++i) header += (i ? "," : "") + c[i];
  put_csv(header + "\n");

  probe_writable(h5_path_);
  errno = 0;
  file_ = H5Fcreate(h5_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  check_hdf5(file_, h5_path_, "creating the file");
  const std::array<hsize_t, 2> dims{0, width_}, maxdims{H5S_UNLIMITED, width_}, chunk{256, width_};
  const hid_t space = H5Screate_simple(2, dims.data(), maxdims.data());
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(plist, 2, chunk.data());
  dataset_ = H5Dcreate2(file_, "series", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  H5Pclose(plist);
  H5Sclose(space);
  std::string names;
  for (const auto& n : c)
    if (n != "label") names += (names.empty() ? "" : ",") + n;
  const hid_t str = H5Tcopy(H5T_C_S1);
  H5Tset_size(str, names.size() + 1);
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(dataset_, "columns", str, scalar, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, str, names.c_str());
  H5Aclose(attr);
  // labels[body index], fixed-length strings
  std::size_t longest = 1;
  for (const auto& b : bodies.bodies) longest = std::max(longest, b.label.size() + 1);
  std::vector<char> labels(bodies.bodies.size() * longest, '\0');
  for (std::size_t i = 0; i < bodies.bodies.size(); ++i) bodies.bodies[i].label.copy(&labels[i * longest], longest - 1);
  H5Tset_size(str, longest);
  const hsize_t nb = bodies.bodies.size();
  const hid_t lspace = H5Screate_simple(1, &nb, nullptr);
  const hid_t lset = H5Dcreate2(file_, "labels", str, lspace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (nb) H5Dwrite(lset, str, H5S_ALL, H5S_ALL, H5P_DEFAULT, labels.data());
  H5Dclose(lset);
  H5Sclose(lspace);
  H5Sclose(scalar);
  H5Tclose(str);
  check_hdf5(dataset_, h5_path_, "creating the series");
  errno = 0;
  check_hdf5(H5Fflush(file_, H5F_SCOPE_GLOBAL), h5_path_, "flushing");
}

BodyWriter::BodyWriter(const std::string& dir, const StateSection& at) {
  csv_path_ = dir + "/bodies.csv", h5_path_ = dir + "/bodies.h5";
  csv_bytes_ = at.get<long>("csv_bytes");
  rows_ = at.get<hsize_t>("rows");
  csv_digest_.value = at.get<std::uint64_t>("csv_digest");
  verify_prefix(csv_path_, csv_bytes_, csv_digest_.value);
  cut_back_to(csv_path_, csv_bytes_);
  csv_ = std::fopen(csv_path_.c_str(), "a");
  check_write(csv_ != nullptr, csv_path_, "opening for appending");
  file_ = H5Fopen(h5_path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) throw CheckpointError(fmt::format("{}: cannot be opened to continue it (missing or damaged)", h5_path_));
  dataset_ = H5Dopen2(file_, "series", H5P_DEFAULT);
  if (dataset_ < 0) throw CheckpointError(fmt::format("{}: has no dataset 'series'", h5_path_));
  hsize_t dims[2] = {0, 0};
  const hid_t space = H5Dget_space(dataset_);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  H5Sclose(space);
  if (dims[0] < rows_)
    throw CheckpointError(fmt::format("{}: holds {} rows, fewer than the {} at the checkpoint", h5_path_, dims[0], rows_));
  width_ = dims[1];
  const std::array<hsize_t, 2> extent{rows_, width_};
  errno = 0;
  check_hdf5(H5Dset_extent(dataset_, extent.data()), h5_path_, "cutting off the rows after the checkpoint");
}

void BodyWriter::verify(const std::string& dir, const StateSection& at) {
  verify_prefix(dir + "/bodies.csv", at.get<long>("csv_bytes"), at.get<std::uint64_t>("csv_digest"));
}

BodyWriter::~BodyWriter() {
  // close() reports errors; a destructor during unwinding cannot.
  if (csv_) std::fclose(csv_);
  if (dataset_ >= 0) H5Dclose(dataset_);
  if (file_ >= 0) H5Fclose(file_);
}

void BodyWriter::put_csv(const std::string& text) {
  errno = 0;
  const bool ok = std::fwrite(text.data(), 1, text.size(), csv_) == text.size() && std::fflush(csv_) == 0;
  check_write(ok, csv_path_, "writing rows");
  csv_bytes_ += static_cast<long>(text.size());
  csv_digest_.add(text.data(), text.size());
}

void BodyWriter::close() {
  errno = 0;
  const bool csv_ok = !csv_ || std::fclose(csv_) == 0;
  csv_ = nullptr;
  check_write(csv_ok, csv_path_, "closing");
  const herr_t set_ok = dataset_ >= 0 ? H5Dclose(dataset_) : 0;
  dataset_ = -1;
  const herr_t file_ok = file_ >= 0 ? H5Fclose(file_) : 0;
  file_ = -1;
  check_hdf5(set_ok < 0 ? set_ok : file_ok, h5_path_, "closing");
}

void BodyWriter::write(const BodyStore& bodies, double time) {
  std::vector<double> block;
  std::string rows;
  for (std::size_t i = 0; i < bodies.bodies.size(); ++i) {
    const Body& b = bodies.bodies[i];
    if (b.motion != BodyMotion::Free) continue;
    const auto& q = b.orientation;
    std::vector<double> v{time,
                          static_cast<double>(i),
                          b.com.x(),
                          b.com.y(),
                          b.com.z(),
                          b.velocity.x(),
                          b.velocity.y(),
                          b.velocity.z(),
                          q.w(),
                          q.x(),
                          q.y(),
                          q.z(),
                          b.angular_velocity.x(),
                          b.angular_velocity.y(),
                          b.angular_velocity.z()};
    for (const auto& load : b.loads) v.insert(v.end(), {load.force.x(), load.force.y(), load.force.z()});
    if (v.size() != width_)
      throw std::logic_error(fmt::format("bodies.csv: body '{}' has {} loads; the file was opened with {}", b.label, b.loads.size(),
                                         (width_ - kMotionNumbers) / 3));
    std::string line = fmt::format("{:.9g},{},{}", v[0], i, b.label);
    for (std::size_t k = 2; k < v.size(); ++k) line += fmt::format(",{:.10g}", v[k]);
    rows += line + "\n";
    block.insert(block.end(), v.begin(), v.end());
  }
  put_csv(rows);
  const hsize_t n = block.size() / width_;
  if (n == 0) return;
  const std::array<hsize_t, 2> size{rows_ + n, width_}, start{rows_, 0}, count{n, width_};
  errno = 0;
  check_hdf5(H5Dset_extent(dataset_, size.data()), h5_path_, "extending the series");
  const hid_t fspace = H5Dget_space(dataset_);
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t mspace = H5Screate_simple(2, count.data(), nullptr);
  const herr_t ok = H5Dwrite(dataset_, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, block.data());
  H5Sclose(mspace);
  H5Sclose(fspace);
  check_hdf5(ok, h5_path_, "writing rows");
  rows_ += n;
  check_hdf5(H5Fflush(file_, H5F_SCOPE_GLOBAL), h5_path_, "flushing");
}

}  // namespace engine
