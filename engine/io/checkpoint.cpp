// SPDX-License-Identifier: MIT
#include "engine/io/checkpoint.hpp"

#include "engine/core/types.hpp"
#include "engine/io/word_digest.hpp"
#include "engine/io/output_manifest.hpp"
#include "engine/io/write_check.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#ifndef FLOE_VERSION
#define FLOE_VERSION "unknown"
#endif

namespace engine {

namespace fs = std::filesystem;

const char* floe_version() { return FLOE_VERSION; }

namespace {

std::uint64_t checksum(const StateArchive& a) {
  WordDigest h;
  auto mix = [&](const unsigned char* p, std::size_t n) { h.add(p, n); };
  a.for_each([&](const std::string& key, const unsigned char* data, std::size_t size) {
    mix(reinterpret_cast<const unsigned char*>(key.data()), key.size());
    const std::uint64_t n = size;
    mix(reinterpret_cast<const unsigned char*>(&n), sizeof(n));
    mix(data, size);
  });
  return h.value();
}

/// The header floe writes in the HDF5 user block (the first kHeaderBytes of the file, which
/// HDF5 skips): printable lines a damaged or foreign file is judged by before HDF5 reads it.
constexpr std::size_t kHeaderBytes = 512;
constexpr const char* kMagic = "floe checkpoint\n";

std::string header_text(std::size_t file_bytes, std::uint64_t digest) {
  return fmt::format("{}format {}\nfloe_version {}\nbytes {}\ndigest {:016x}\n", kMagic, kCheckpointFormat, floe_version(),
                     file_bytes, digest);
}

/// What the header says, or why it cannot be read.
struct Header {
  int format = -1;
  std::string version;
  std::size_t bytes = 0;
  std::uint64_t digest = 0;
};

/// Only printable ASCII of a field a damaged file may hold anything in.
std::string printable(const std::string& s) {
  std::string out;
  for (const char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  return out;
}

Header parse_header(const std::string& path, const char* text, std::size_t size) {
  const std::string magic(kMagic);
  if (size < magic.size() || std::string(text, magic.size()) != magic)
    throw CheckpointError(fmt::format("{}: not a floe checkpoint (it does not start with floe's checkpoint header; damaged, "
                                      "or another kind of file)", path));
  Header h;
  const std::string body(text + magic.size(), text + std::min(size, kHeaderBytes));
  std::size_t at = 0;
  while (at < body.size()) {
    const auto end = body.find('\n', at);
    if (end == std::string::npos) break;
    const std::string line = body.substr(at, end - at);
    at = end + 1;
    const auto space = line.find(' ');
    if (space == std::string::npos) continue;
    const std::string key = line.substr(0, space), value = line.substr(space + 1);
    try {
      if (key == "format") h.format = std::stoi(value);
      else if (key == "floe_version") h.version = printable(value);
      else if (key == "bytes") h.bytes = std::stoull(value);
      else if (key == "digest") h.digest = std::stoull(value, nullptr, 16);
    } catch (const std::exception&) {
      throw CheckpointError(fmt::format("{}: damaged header (line '{}')", path, printable(line)));
    }
  }
  if (h.format < 0 || h.version.empty() || h.bytes == 0)
    throw CheckpointError(fmt::format("{}: damaged header (no format, version or length)", path));
  return h;
}

void write_bytes(hid_t file, const std::string& path, const std::string& name, const unsigned char* data, std::size_t size,
                 hid_t lcpl) {
  const hsize_t n = size;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t set = H5Dcreate2(file, name.c_str(), H5T_NATIVE_UCHAR, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) H5Sclose(space);
  check_hdf5(set, path, "creating a checkpoint entry");
  const herr_t ok = n > 0 ? H5Dwrite(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
  const herr_t closed = H5Dclose(set);
  H5Sclose(space);
  check_hdf5(ok < 0 ? ok : closed, path, "writing a checkpoint entry");
}

template <class T>
void write_attribute(hid_t file, const std::string& path, const char* name, hid_t type, const T* value, std::size_t size = 0) {
  const hid_t space = H5Screate(H5S_SCALAR);
  hid_t t = type;
  if (size) t = H5Tcopy(H5T_C_S1), H5Tset_size(t, size);
  const hid_t attr = H5Acreate2(file, name, t, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t ok = attr >= 0 ? H5Awrite(attr, t, value) : -1;
  if (attr >= 0) H5Aclose(attr);
  if (size) H5Tclose(t);
  H5Sclose(space);
  check_hdf5(ok, path, "writing a checkpoint attribute");
}

void sync_path(const std::string& path, bool directory) {
  errno = 0;
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  check_write(fd >= 0, path, "opening to sync");
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  check_write(ok, path, "syncing to disk");
}

/// The memory of HDF5's core driver, owned by floe (H5Pset_file_image_callbacks): HDF5 grows it
/// as the file grows and gives it up at H5Fclose, so the closed file's bytes are written from
/// where HDF5 built them. H5Fget_file_image, used before, copied them, and the copy and the
/// driver's memory were both alive: two copies of the state, ~500 bytes a particle of the run's
/// peak in the 3D paper case. The driver's memory starts with the user block (floe's header
/// goes there) and holds the file's bytes up to its end; past the end is the driver's slack.
struct CoreImage {
  void* memory = nullptr;
  std::size_t capacity = 0;
  bool released = false;  ///< HDF5 closed the file and let go of `memory`
  CoreImage() = default;
  CoreImage(const CoreImage&) = delete;
  CoreImage& operator=(const CoreImage&) = delete;
  ~CoreImage() { std::free(memory); }
  unsigned char* bytes() const { return static_cast<unsigned char*>(memory); }

  static void* on_malloc(std::size_t size, H5FD_file_image_op_t op, void* self) {
    void* p = std::malloc(size);
    if (op == H5FD_FILE_IMAGE_OP_FILE_OPEN) static_cast<CoreImage*>(self)->own(p, size);
    return p;
  }
  static void* on_memcpy(void* dest, const void* src, std::size_t size, H5FD_file_image_op_t, void*) {
    return std::memcpy(dest, src, size);
  }
  static void* on_realloc(void* ptr, std::size_t size, H5FD_file_image_op_t op, void* self) {
    auto* image = static_cast<CoreImage*>(self);
    void* p = std::realloc(ptr, size);
    if (p && (op == H5FD_FILE_IMAGE_OP_FILE_RESIZE || ptr == image->memory)) image->own(p, size);
    return p;
  }
  static herr_t on_free(void* ptr, H5FD_file_image_op_t op, void* self) {
    auto* image = static_cast<CoreImage*>(self);
    if (ptr && ptr == image->memory && op == H5FD_FILE_IMAGE_OP_FILE_CLOSE) {
      image->released = true;  // kept: ours now
      return 0;
    }
    if (ptr == image->memory) image->memory = nullptr, image->capacity = 0;  // given up another way
    std::free(ptr);
    return 0;
  }
  static void* same(void* self) { return self; }
  static herr_t nothing(void*) { return 0; }
  void own(void* p, std::size_t size) { memory = p, capacity = size; }
  H5FD_file_image_callbacks_t callbacks() {
    return {&on_malloc, &on_memcpy, &on_realloc, &on_free, &same, &nothing, this};
  }
};

/// checkpoint.h5 -> checkpoint.prev.h5, checkpoint.rank001.h5 -> checkpoint.rank001.prev.h5.
std::string previous_name(const std::string& name) {
  const std::string ext = ".h5";
  if (name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0)
    return name.substr(0, name.size() - ext.size()) + ".prev.h5";
  return name + ".prev";
}

}  // namespace

CheckpointNames checkpoint_names(int rank, int ranks) {
  if (ranks <= 1) return {"checkpoint.h5", "checkpoint.prev.h5"};
  const std::string current = fmt::format("checkpoint.rank{:03d}.h5", rank);
  return {current, previous_name(current)};
}

void write_checkpoint(const std::string& dir, const StateArchive& archive, const std::string& name, bool keep_previous) {
  stage_checkpoint(dir, archive, name);
  commit_checkpoint(dir, name, keep_previous);
}

void discard_checkpoint(const std::string& dir, const std::string& name) {
  std::remove(((fs::path(dir) / name).string() + ".tmp").c_str());
}

void stage_checkpoint(const std::string& dir, const StateArchive& archive, const std::string& name) {
  const std::string final_path = (fs::path(dir) / name).string();
  const std::string tmp = final_path + ".tmp";
  const std::string prev = (fs::path(dir) / previous_name(name)).string();
  for (const auto& p : {tmp, final_path, prev, prev + ".tmp"}) record_output(p);
  probe_writable(tmp);
  // The HDF5 file is built in memory (the core driver, no backing store) and written by floe:
  // a full disk fails floe's own write, never HDF5's, which left the file open and crashed at
  // exit. The user block holds floe's header: format, version, length and digest.
  CoreImage image;
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 22, 0);
  const H5FD_file_image_callbacks_t callbacks = image.callbacks();
  H5Pset_file_image_callbacks(fapl, const_cast<H5FD_file_image_callbacks_t*>(&callbacks));
  const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_userblock(fcpl, kHeaderBytes);
  const std::string image_name = fmt::format("{}.in-memory.{}", tmp, ::getpid());
  const hid_t file = H5Fcreate(image_name.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  H5Pclose(fapl), H5Pclose(fcpl);
  if (file < 0) std::remove(tmp.c_str());
  check_hdf5(file, tmp, "creating the checkpoint in memory");
  try {
    const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    std::string keys;
    archive.for_each([&](const std::string& key, const unsigned char* data, std::size_t size) {
      write_bytes(file, tmp, "state/" + key, data, size, lcpl);
      keys += key, keys += '\0';
    });
    write_bytes(file, tmp, "keys", reinterpret_cast<const unsigned char*>(keys.data()), keys.size(), lcpl);
    H5Pclose(lcpl);
    const int format = kCheckpointFormat;
    write_attribute(file, tmp, "format", H5T_NATIVE_INT, &format);
    const std::string version = floe_version();
    write_attribute(file, tmp, "floe_version", 0, version.c_str(), version.size() + 1);
    const std::uint64_t sum = checksum(archive);
    write_attribute(file, tmp, "checksum", H5T_NATIVE_UINT64, &sum);
  } catch (...) {
    H5Fclose(file);
    std::remove(tmp.c_str());
    throw;
  }
  // The file's length (its end, less the user block) before it is closed; the close writes the
  // final superblock into the driver's memory and hands that memory to `image`.
  const bool flushed = H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0;
  const ssize_t size = flushed ? H5Fget_file_image(file, nullptr, 0) : -1;
  const bool closed = H5Fclose(file) >= 0;
  const std::size_t length = kHeaderBytes + static_cast<std::size_t>(std::max<ssize_t>(size, 0));
  if (size <= 0 || !closed || !image.released || length > image.capacity) {
    std::remove(tmp.c_str());
    check_hdf5(-1, tmp, "building the checkpoint in memory");
  }
  WordDigest digest;
  digest.add(image.bytes() + kHeaderBytes, length - kHeaderBytes);
  const std::string header = header_text(length, digest.value());
  std::memset(image.bytes(), 0, kHeaderBytes);  // the rest of the 512 bytes is 0
  std::memcpy(image.bytes(), header.data(), header.size());
  errno = 0;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  bool ok = fd >= 0;
  for (std::size_t at = 0; ok && at < length;) {
    const ssize_t n = ::write(fd, image.bytes() + at, length - at);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) at += static_cast<std::size_t>(n);
    else if (n == 0) errno = ENOSPC;
  }
  // On disk before it replaces anything: a crash after the rename finds the new file whole.
  ok = ok && ::fsync(fd) == 0;
  const int err = errno;
  if (fd >= 0) ok = (::close(fd) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    errno = err;
    check_write(false, tmp, "writing the checkpoint");
  }
}

void commit_checkpoint(const std::string& dir, const std::string& name, bool keep_previous) {
  const std::string final_path = (fs::path(dir) / name).string();
  const std::string tmp = final_path + ".tmp";
  std::error_code ec;
  if (keep_previous && fs::exists(final_path, ec)) {
    // The previous checkpoint gets its second name by a hard link renamed over the old one, so
    // that at every moment checkpoint.h5 is a whole checkpoint (the old or the new one): moving
    // it away first left a moment without one, and a kill -9 there left only .prev and .tmp.
    const std::string prev = (fs::path(dir) / previous_name(name)).string();
    const std::string prev_tmp = prev + ".tmp";
    std::remove(prev_tmp.c_str());
    errno = 0;
    if (::link(final_path.c_str(), prev_tmp.c_str()) == 0) {
      check_write(std::rename(prev_tmp.c_str(), prev.c_str()) == 0, prev, "keeping the previous checkpoint");
    } else {  // a file system without hard links: the old way, with its short gap
      errno = 0;
      check_write(std::rename(final_path.c_str(), prev.c_str()) == 0, prev, "keeping the previous checkpoint");
    }
  }
  errno = 0;
  check_write(std::rename(tmp.c_str(), final_path.c_str()) == 0, final_path, "replacing the checkpoint");
  sync_path(dir, true);
}

void verify_checkpoint_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw CheckpointError(fmt::format("{}: is a folder, not a checkpoint file", path));
  if (!fs::is_regular_file(path, ec)) throw CheckpointError(fmt::format("{}: no such checkpoint file", path));
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw CheckpointError(fmt::format("{}: cannot be read ({})", path, std::strerror(errno)));
  std::vector<char> buffer(1 << 20);
  const std::size_t got = std::fread(buffer.data(), 1, kHeaderBytes, f);
  Header h;
  try {
    h = parse_header(path, buffer.data(), got);
  } catch (...) {
    std::fclose(f);
    throw;
  }
  if (h.format != kCheckpointFormat || h.version != floe_version()) {
    std::fclose(f);
    throw CheckpointError(fmt::format("{}: written by floe {} (checkpoint format {}); this is floe {} (format {}): a checkpoint "
                                      "resumes only in the version that wrote it",
                                      path, h.version, h.format, floe_version(), kCheckpointFormat));
  }
  WordDigest digest;
  std::size_t total = got;
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), f)) > 0;) digest.add(buffer.data(), n), total += n;
  std::fclose(f);
  if (total != h.bytes)
    throw CheckpointError(fmt::format("{}: damaged: {} bytes where its header says {} ({})", path, total, h.bytes,
                                      total < h.bytes ? "truncated" : "something was appended"));
  if (digest.value() != h.digest)
    throw CheckpointError(fmt::format("{}: damaged: its contents do not match the digest in its header", path));
}

StateArchive read_checkpoint(const std::string& path) {
  // floe's header first: a damaged or foreign file is named before HDF5 reads a byte of it (and
  // HDF5's own error stack, printed by default, is kept off the terminal).
  verify_checkpoint_file(path);
  H5E_auto2_t printer = nullptr;
  void* printer_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &printer, &printer_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  struct RestorePrinting {
    H5E_auto2_t f;
    void* d;
    ~RestorePrinting() { H5Eset_auto2(H5E_DEFAULT, f, d); }
  } restore{printer, printer_data};
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw CheckpointError(fmt::format("{}: not a readable HDF5 file (damaged)", path));
  StateArchive a;
  auto fail = [&](const std::string& what) {
    H5Fclose(file);
    throw CheckpointError(fmt::format("{}: {}", path, what));
  };
  auto read_bytes = [&](const std::string& name, std::vector<unsigned char>& out) -> bool {
    if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) return false;
    const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (set < 0) return false;
    const hid_t space = H5Dget_space(set);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    H5Sclose(space);
    out.resize(n > 0 ? as_size(n) : 0);
    const herr_t ok = n > 0 ? H5Dread(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) : 0;
    H5Dclose(set);
    return ok >= 0 && n >= 0;
  };
  auto attribute = [&](const char* name, hid_t type, void* value) -> bool {
    if (H5Aexists(file, name) <= 0) return false;
    const hid_t attr = H5Aopen(file, name, H5P_DEFAULT);
    const herr_t ok = attr >= 0 ? H5Aread(attr, type, value) : -1;
    if (attr >= 0) H5Aclose(attr);
    return ok >= 0;
  };
  std::uint64_t sum = 0;
  if (!attribute("checksum", H5T_NATIVE_UINT64, &sum)) fail("damaged: no 'checksum' attribute");
  std::vector<unsigned char> keys;
  if (!read_bytes("keys", keys)) fail("damaged: its list of entries cannot be read");
  std::size_t start = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] != '\0') continue;
    const std::string key(keys.begin() + static_cast<std::ptrdiff_t>(start), keys.begin() + static_cast<std::ptrdiff_t>(i));
    start = i + 1;
    if (!read_bytes("state/" + key, a.entries[key])) fail(fmt::format("damaged: entry '{}' cannot be read", key));
  }
  H5Fclose(file);
  if (checksum(a) != sum)
    throw CheckpointError(fmt::format("{}: damaged: its checksum does not match its contents", path));
  return a;
}

std::string newest_checkpoint(const std::string& dir) {
  std::error_code ec;
  for (const char* name : {"checkpoint.h5", "checkpoint.prev.h5"}) {
    const auto p = fs::path(dir) / name;
    if (fs::is_regular_file(p, ec)) return p.string();
    if (fs::exists(p, ec))  // a folder or a device in its place: never slip past it to the older one
      throw CheckpointError(fmt::format("{}: is not a regular file (a folder?); it stands where floe keeps its checkpoint: "
                                        "move it away, or give --checkpoint FILE", p.string()));
  }
  if (!fs::is_directory(dir, ec)) throw CheckpointError(fmt::format("{}: no such folder (give the --out folder of a run)", dir));
  if (const int ranks = checkpoint_ranks(dir); ranks > 1)
    throw CheckpointError(fmt::format("{}: holds the checkpoint of a run on {} ranks (checkpoint.rank000.h5, ...); resume it "
                                      "on as many: mpirun -np {} floe resume {}", dir, ranks, ranks, dir));
  throw CheckpointError(fmt::format("{}: holds no checkpoint.h5 (the run wrote none: give [output] checkpoint_every or "
                                    "--checkpoint-every, or stop it with Ctrl-C, which writes one)", dir));
}

int checkpoint_ranks(const std::string& dir) {
  const auto names = checkpoint_names(0, 2);
  std::error_code ec;
  for (const auto& name : {names.current, names.previous}) {
    const auto p = fs::path(dir) / name;
    if (!fs::is_regular_file(p, ec)) continue;
    try {
      const StateArchive a = read_checkpoint(p.string());
      const StateSection meta(a, "meta/");
      return meta.has("ranks") ? meta.get<int>("ranks") : 0;
    } catch (const CheckpointError&) {
    }
  }
  return 0;
}

}  // namespace engine
