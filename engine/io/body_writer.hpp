// SPDX-License-Identifier: MIT
#pragma once
/// @file The per-body time series of the free rigid bodies: DIR/bodies.csv and DIR/bodies.h5.
///
/// One row per free body and output time, columns
///   t,body,label,x,y,z,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz, then three per registered body load
/// (SI units; x.. centre of mass, v.. its velocity, q.. orientation quaternion, w.. angular
/// velocity in the world frame; the built-in loads give fhx,fhy,fhz the hydrodynamic and
/// fcx,fcy,fcz the contact force on the body, as held over the last step). bodies.h5 holds the
/// same numbers: dataset `series` (every column but `label`, named in its attribute `columns`)
/// and `labels` (label per body index). Both files are flushed after every output time, so a
/// killed run keeps its rows.
#include "engine/store/body_store.hpp"
#include "engine/store/state.hpp"

#include <hdf5.h>

#include <cstdio>
#include <string>
#include <vector>

#include "engine/io/fnv1a.hpp"

namespace engine {

class BodyWriter {
 public:
  /// The CSV header, in order: the motion, then fx, fy, fz of each of the store's load channels.
  static std::vector<std::string> columns(const BodyStore& bodies);
  /// Opens DIR/bodies.csv and DIR/bodies.h5 for the free bodies of `bodies`.
  BodyWriter(const std::string& dir, const BodyStore& bodies);
  /// Continues the files of a run at the point a checkpoint recorded (see save()): rows
  /// written after it are cut off. Throws CheckpointError if the files do not match.
  BodyWriter(const std::string& dir, const StateSection& at);
  ~BodyWriter();
  void save(StateSection& out) const {
    out.put("csv_bytes", csv_bytes_), out.put("csv_digest", csv_digest_.value), out.put("rows", rows_);
  }
  /// Proves bodies.csv in `dir` still starts with what the run wrote (verify_prefix); reads only.
  static void verify(const std::string& dir, const StateSection& at);
  BodyWriter(const BodyWriter&) = delete;
  BodyWriter& operator=(const BodyWriter&) = delete;
  void write(const BodyStore& bodies, double time);
  void close();  ///< closes both files and checks (a full disk can make a close fail)

 private:
  void put_csv(const std::string& text);
  std::FILE* csv_ = nullptr;
  std::string csv_path_, h5_path_;
  hid_t file_ = -1, dataset_ = -1;
  hsize_t rows_ = 0;
  hsize_t width_ = 0;  ///< numbers a row (every column but `label`)
  long csv_bytes_ = 0;
  Fnv1a csv_digest_;
};

}  // namespace engine
