// SPDX-License-Identifier: MIT
#pragma once
/// @file The state of a run as named byte arrays: what a checkpoint holds.
///
/// A checkpoint is one StateArchive: a map from a path-like key ("columns/position",
/// "resources/clock/time", "systems/observe/drift[d1]/max") to the raw bytes of a value. Raw
/// bytes, not text: a resumed run must continue with the very same doubles. Whoever owns a
/// piece of state writes it through a StateSection, which puts its prefix before every key:
///
/// @code
/// void save(engine::StateSection& out) const override { out.put("max", max_); out.put_vector("start", start_); }
/// void load(const engine::StateSection& in) override { max_ = in.get<double>("max"); in.get_vector("start", start_); }
/// @endcode
/// Values are trivially copyable types or fixed-size Eigen types (Vec3, Mat3, quaternions):
/// anything whose bytes are its value. A key that is missing or has the wrong size is a
/// CheckpointError naming it (a checkpoint of another floe version, or damaged).
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace engine {

/// A checkpoint that cannot be used: another version, a missing or damaged entry.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StateArchive {
  std::map<std::string, std::vector<unsigned char>> entries;
  /// Entries that point at live memory instead of holding a copy (the particle columns while a
  /// checkpoint is written: a copy would raise the run's peak memory by the whole store, 370
  /// bytes a particle in the 3D paper case). Valid only while the run waits for the write; keys
  /// never repeat those of `entries`. A checkpoint read back holds everything in `entries`.
  std::map<std::string, std::pair<const unsigned char*, std::size_t>> borrowed;

  /// Every entry, owned or borrowed, in key order (what the writer and the checksum see).
  template <class F>
  void for_each(F&& f) const {
    auto a = entries.begin();
    auto b = borrowed.begin();
    while (a != entries.end() || b != borrowed.end()) {
      if (b == borrowed.end() || (a != entries.end() && a->first < b->first)) {
        f(a->first, a->second.data(), a->second.size());
        ++a;
      } else {
        f(b->first, b->second.first, b->second.second);
        ++b;
      }
    }
  }
};

class StateSection {
 public:
  StateSection(StateArchive& archive, std::string prefix) : archive_(&archive), prefix_(std::move(prefix)) {}
  StateSection(const StateArchive& archive, std::string prefix)
      : archive_(const_cast<StateArchive*>(&archive)), prefix_(std::move(prefix)), read_only_(true) {}

  /// A section inside this one: keys "<prefix>/<name>/...".
  StateSection sub(std::string_view name) const {
    StateSection s(*archive_, prefix_ + std::string(name) + "/");
    s.read_only_ = read_only_;
    return s;
  }
  const std::string& prefix() const { return prefix_; }
  bool has(std::string_view key) const { return archive_->entries.count(full(key)) != 0; }

  template <class T>
  void put(std::string_view key, const T& value) {
    static_assert(!std::is_pointer_v<T>, "a pointer's bytes are no state");
    put_bytes(key, &value, sizeof(T));
  }
  template <class T>
  void put_vector(std::string_view key, const std::vector<T>& values) {
    static_assert(!std::is_pointer_v<T>, "a pointer's bytes are no state");
    put_bytes(key, values.data(), values.size() * sizeof(T));
  }
  void put_string(std::string_view key, const std::string& text) { put_bytes(key, text.data(), text.size()); }
  /// A list of strings, each ended by a NUL.
  void put_strings(std::string_view key, const std::vector<std::string>& texts) {
    std::string joined;
    for (const auto& t : texts) joined += t, joined += '\0';
    put_string(key, joined);
  }

  template <class T>
  T get(std::string_view key) const {
    const auto& b = bytes(key);
    if (b.size() != sizeof(T)) throw CheckpointError(size_message(key, b.size(), sizeof(T)));
    T value;
    std::memcpy(static_cast<void*>(&value), b.data(), sizeof(T));
    return value;
  }
  template <class T>
  void get_vector(std::string_view key, std::vector<T>& out) const {
    const auto& b = bytes(key);
    if (b.size() % sizeof(T) != 0) throw CheckpointError(size_message(key, b.size(), sizeof(T)));
    out.resize(b.size() / sizeof(T));
    if (!b.empty()) std::memcpy(static_cast<void*>(out.data()), b.data(), b.size());
  }
  std::string get_string(std::string_view key) const {
    const auto& b = bytes(key);
    return std::string(b.begin(), b.end());
  }
  std::vector<std::string> get_strings(std::string_view key) const {
    const std::string joined = get_string(key);
    std::vector<std::string> out;
    std::size_t start = 0;
    for (std::size_t i = 0; i < joined.size(); ++i)
      if (joined[i] == '\0') out.push_back(joined.substr(start, i - start)), start = i + 1;
    return out;
  }
  /// The raw bytes of an entry (throws CheckpointError if it is missing).
  const std::vector<unsigned char>& bytes(std::string_view key) const {
    const auto it = archive_->entries.find(full(key));
    if (it == archive_->entries.end())
      throw CheckpointError("it has no entry '" + full(key) + "' (written by another floe version, or damaged)");
    return it->second;
  }
  /// Records where `size` bytes live without copying them: they must stay unchanged until the
  /// archive has been written (see StateArchive::borrowed).
  void put_view(std::string_view key, const void* data, std::size_t size) {
    if (read_only_) throw std::logic_error("StateSection: write into a checkpoint being read");
    archive_->borrowed[full(key)] = {static_cast<const unsigned char*>(data), size};
  }
  void put_bytes(std::string_view key, const void* data, std::size_t size) {
    if (read_only_) throw std::logic_error("StateSection: write into a checkpoint being read");
    auto& b = archive_->entries[full(key)];
    b.resize(size);
    if (size) std::memcpy(b.data(), data, size);
  }

 private:
  std::string full(std::string_view key) const { return prefix_ + std::string(key); }
  std::string size_message(std::string_view key, std::size_t got, std::size_t unit) const {
    return "its entry '" + full(key) + "' holds " + std::to_string(got) + " bytes where " +
           std::to_string(unit) + " (or a multiple) were expected (written by another floe version, or damaged)";
  }
  StateArchive* archive_;
  std::string prefix_;
  bool read_only_ = false;
};

}  // namespace engine
