// SPDX-License-Identifier: MIT
#include "engine/io/body_writer.hpp"

#include "engine/core/error.hpp"

#include <fmt/format.h>

#include <array>

namespace engine {

namespace {
constexpr std::size_t kNumeric = 21;  // every column but `label`
}

const std::vector<std::string>& BodyWriter::columns() {
  static const std::vector<std::string> c{"t",  "body", "label", "x",  "y",   "z",   "vx",  "vy",  "vz",  "qw",  "qx",
                                          "qy", "qz",   "wx",    "wy", "wz",  "fhx", "fhy", "fhz", "fcx", "fcy", "fcz"};
  return c;
}

BodyWriter::BodyWriter(const std::string& dir, const BodyStore& bodies) {
  const std::string csv_path = dir + "/bodies.csv", h5_path = dir + "/bodies.h5";
  csv_ = std::fopen(csv_path.c_str(), "w");
  if (!csv_) throw std::runtime_error("cannot write " + csv_path);
  const auto& c = columns();
  for (std::size_t i = 0; i < c.size(); ++i) std::fprintf(csv_, "%s%s", i ? "," : "", c[i].c_str());
  std::fprintf(csv_, "\n");

  file_ = H5Fcreate(h5_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error("cannot write " + h5_path);
  const std::array<hsize_t, 2> dims{0, kNumeric}, maxdims{H5S_UNLIMITED, kNumeric}, chunk{256, kNumeric};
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
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
}

BodyWriter::~BodyWriter() {
  if (csv_) std::fclose(csv_);
  if (dataset_ >= 0) H5Dclose(dataset_);
  if (file_ >= 0) H5Fclose(file_);
}

void BodyWriter::write(const BodyStore& bodies, double time) {
  std::vector<double> block;
  for (std::size_t i = 0; i < bodies.bodies.size(); ++i) {
    const Body& b = bodies.bodies[i];
    if (b.motion != BodyMotion::Free) continue;
    const auto& q = b.orientation;
    const std::array<double, kNumeric> v{time,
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
                                         b.angular_velocity.z(),
                                         b.force_hydro.x(),
                                         b.force_hydro.y(),
                                         b.force_hydro.z(),
                                         b.force_contact.x(),
                                         b.force_contact.y(),
                                         b.force_contact.z()};
    std::string line = fmt::format("{:.9g},{},{}", v[0], i, b.label);
    for (std::size_t k = 2; k < kNumeric; ++k) line += fmt::format(",{:.10g}", v[k]);
    std::fprintf(csv_, "%s\n", line.c_str());
    block.insert(block.end(), v.begin(), v.end());
  }
  std::fflush(csv_);
  const hsize_t n = block.size() / kNumeric;
  if (n == 0) return;
  const std::array<hsize_t, 2> size{rows_ + n, kNumeric}, start{rows_, 0}, count{n, kNumeric};
  H5Dset_extent(dataset_, size.data());
  const hid_t fspace = H5Dget_space(dataset_);
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t mspace = H5Screate_simple(2, count.data(), nullptr);
  H5Dwrite(dataset_, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, block.data());
  H5Sclose(mspace);
  H5Sclose(fspace);
  rows_ += n;
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
}

}  // namespace engine
