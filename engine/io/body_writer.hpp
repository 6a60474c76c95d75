// SPDX-License-Identifier: MIT
#pragma once
/// @file The per-body time series of the free rigid bodies: DIR/bodies.csv and DIR/bodies.h5.
///
/// One row per free body and output time, columns
///   t,body,label,x,y,z,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,fhx,fhy,fhz,fcx,fcy,fcz
/// (SI units; x.. centre of mass, v.. its velocity, q.. orientation quaternion, w.. angular
/// velocity in the world frame, fh.. hydrodynamic and fc.. contact force on the body, both as
/// held over the last step). bodies.h5 holds the same numbers: dataset `series` (rows x 21,
/// every column but `label`, named in its attribute `columns`) and `labels` (label per body
/// index). Both files are flushed after every output time, so a killed run keeps its rows.
#include "engine/store/body_store.hpp"
#include "engine/store/state.hpp"

#include <hdf5.h>

#include <cstdio>
#include <string>
#include <vector>

namespace engine {

class BodyWriter {
 public:
  static const std::vector<std::string>& columns();  ///< the CSV header, in order
  /// Opens DIR/bodies.csv and DIR/bodies.h5 for the free bodies of `bodies`.
  BodyWriter(const std::string& dir, const BodyStore& bodies);
  /// Continues the files of a run at the point a checkpoint recorded (see save()): rows
  /// written after it are cut off. Throws CheckpointError if the files do not match.
  BodyWriter(const std::string& dir, const StateSection& at);
  ~BodyWriter();
  void save(StateSection& out) const { out.put("csv_bytes", csv_bytes_), out.put("rows", rows_); }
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
  long csv_bytes_ = 0;
};

}  // namespace engine
