// SPDX-License-Identifier: MIT
#pragma once
/// @file Structure-of-arrays particle store.
///
/// One column (std::vector) per declared component; all columns have the same length. Particle
/// kinds occupy contiguous index ranges in the order of their numbers, fixed when the scene is
/// built (see ParticleStore::range). Reordering for memory locality permutes every column inside
/// one range, so indices change: a persistent `particle_id` column (the LAMMPS "tag") names a
/// particle across reorderings, and error messages use it.
#include "engine/core/error.hpp"
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"
#include "engine/store/particle_kind.hpp"

#include <array>
#include <cstddef>
#include <cstring>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <typeinfo>
#include <vector>

namespace engine {

/// Value types the snapshot writer knows how to write.
enum class ColumnType { Float64, Vector3, Int32, UInt8, Other };

template <class T>
constexpr ColumnType column_type_of() {
  if constexpr (std::is_same_v<T, double>) return ColumnType::Float64;
  else if constexpr (std::is_same_v<T, Vec3>) return ColumnType::Vector3;
  else if constexpr (std::is_same_v<T, std::int32_t>) return ColumnType::Int32;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return ColumnType::UInt8;
  else return ColumnType::Other;
}

class ColumnBase {
 public:
  virtual ~ColumnBase() = default;
  virtual void resize(std::size_t n) = 0;
  /// new[begin + k] = old[begin + perm[k]] for k in [0, perm.size()), in place; `done` is
  /// scratch of perm.size() bytes, all zero on entry and on return.
  virtual void permute(std::size_t begin, std::span<const Index> perm, std::span<std::uint8_t> done) = 0;
  /// new[j] = old[from[j]], or a default value where from[j] < 0; the column gets from.size()
  /// values (a domain decomposition's migration keeps some particles and makes room for others).
  virtual void gather(std::span<const Index> from) = 0;
  /// Copies the values of particles idx[j] to out + j * stride + offset (raw bytes: a message).
  virtual void pack(std::span<const Index> idx, std::byte* out, std::size_t stride, std::size_t offset) const = 0;
  /// values[first + j] = the value at in + j * stride + offset, for j < count.
  virtual void unpack(std::size_t first, std::size_t count, const std::byte* in, std::size_t stride,
                      std::size_t offset) = 0;
  virtual const void* data() const = 0;
  virtual void* mutable_data() = 0;  ///< for a checkpoint's restore: the column's raw bytes
  virtual std::size_t value_size() const = 0;  ///< bytes of one value
  virtual std::size_t length() const = 0;
  virtual const std::type_info& value_type() const = 0;
  std::string name, units;
  ColumnType type = ColumnType::Other;
  bool output = false;
};

template <class T>
class Column final : public ColumnBase {
 public:
  void resize(std::size_t n) override { values.resize(n, default_value()); }
  void permute(std::size_t begin, std::span<const Index> perm, std::span<std::uint8_t> done) override {
    // Cycle by cycle, one value held aside: no second copy of the column (a copy per column
    // was ~50 bytes a particle of peak memory). Each value is copied exactly once.
    T* v = values.data() + begin;
    for (std::size_t start = 0; start < perm.size(); ++start) {
      if (done[start]) continue;
      const T held = v[start];
      std::size_t k = start;
      for (;;) {
        done[k] = 1;
        const auto from = as_size(perm[k]);
        if (from == start) {
          v[k] = held;
          break;
        }
        v[k] = v[from];
        k = from;
      }
    }
    for (std::size_t k = 0; k < perm.size(); ++k) done[k] = 0;
  }
  void gather(std::span<const Index> from) override {
    std::vector<T> out(from.size(), default_value());
    for (std::size_t j = 0; j < from.size(); ++j)
      if (from[j] >= 0) out[j] = values[static_cast<std::size_t>(from[j])];
    values.swap(out);
  }
  void pack(std::span<const Index> idx, std::byte* out, std::size_t stride, std::size_t offset) const override {
    for (std::size_t j = 0; j < idx.size(); ++j)
      std::memcpy(out + j * stride + offset, bytes_of(values[static_cast<std::size_t>(idx[j])]), sizeof(T));
  }
  void unpack(std::size_t first, std::size_t count, const std::byte* in, std::size_t stride,
              std::size_t offset) override {
    for (std::size_t j = 0; j < count; ++j) std::memcpy(bytes_of(values[first + j]), in + j * stride + offset, sizeof(T));
  }
  const void* data() const override { return values.data(); }
  void* mutable_data() override { return values.data(); }
  std::size_t value_size() const override { return sizeof(T); }
  std::size_t length() const override { return values.size(); }
  const std::type_info& value_type() const override { return typeid(T); }
  std::vector<T> values;

 private:
  static T default_value() {
    if constexpr (std::is_same_v<T, Vec3>) return Vec3::Zero();  // Eigen leaves T{} uninitialised
    else return T{};
  }
  // Values travel as raw bytes between processes of the same build: plain numbers and Eigen's
  // fixed-size vectors, whose bytes are their array of doubles.
  static_assert(std::is_trivially_copyable_v<T> || std::is_same_v<T, Vec3>);
  static void* bytes_of(T& v) {
    if constexpr (std::is_same_v<T, Vec3>) return v.data();
    else return &v;
  }
  static const void* bytes_of(const T& v) {
    if constexpr (std::is_same_v<T, Vec3>) return v.data();
    else return &v;
  }
};

/// Half-open index range [begin, end).
struct IndexRange {
  Index begin = 0, end = 0;
  Index size() const { return end - begin; }
  bool contains(Index i) const { return i >= begin && i < end; }
};

class ParticleStore {
 public:
  /// Creates the column of component C if it does not exist yet (idempotent).
  template <ComponentType C>
  std::vector<typename C::value_type>& declare() {
    auto it = columns_.find(std::string(C::kName));
    if (it == columns_.end()) {
      auto col = std::make_unique<Column<typename C::value_type>>();
      col->name = std::string(C::kName);
      col->units = std::string(C::kUnits);
      col->type = column_type_of<typename C::value_type>();
      col->output = C::kOutput;
      col->resize(size_);
      auto* raw = col.get();
      columns_.emplace(col->name, std::move(col));
      return raw->values;
    }
    return typed<typename C::value_type>(*it->second).values;
  }

  template <ComponentType C>
  std::vector<typename C::value_type>& column() {
    return declare<C>();
  }

  template <ComponentType C>
  bool has() const {
    return columns_.count(std::string(C::kName)) != 0;
  }

  std::size_t size() const { return size_; }
  /// Sets the kinds (their names, in kind order), the number of particles of each and so the
  /// kind ranges; every column is resized.
  void set_layout(std::vector<std::string> kind_names, const std::vector<Index>& count_per_kind);
  std::size_t kind_count() const { return ranges_.size(); }
  const std::string& kind_name(std::size_t k) const { return kind_names_.at(k); }
  IndexRange range(std::size_t k) const { return ranges_.at(k); }
  template <ParticleKindEnum K>
  IndexRange range(K k) const {
    return range(kind_number(k));
  }
  /// The union of the ranges of kinds [first, last] (they are adjacent).
  template <ParticleKindEnum K>
  IndexRange range(K first, K last) const {
    return {range(first).begin, range(last).end};
  }
  /// The kind number of particle i.
  std::size_t kind_of(Index i) const;

  /// Owned particles and ghosts. On one process every particle is owned. In a domain-decomposed
  /// run each kind range holds this process's own particles first and then its ghosts: copies of
  /// other processes' particles within reach, there so that neighbour lists and operators see
  /// the whole neighbourhood; they are overwritten from their owners, never integrated or counted.
  IndexRange owned_range(std::size_t k) const {
    const auto r = ranges_.at(k);
    return {r.begin, r.end - ghosts_.at(k)};
  }
  IndexRange ghost_range(std::size_t k) const {
    const auto r = ranges_.at(k);
    return {r.end - ghosts_.at(k), r.end};
  }
  template <ParticleKindEnum K>
  IndexRange owned_range(K k) const {
    return owned_range(kind_number(k));
  }
  template <ParticleKindEnum K>
  IndexRange ghost_range(K k) const {
    return ghost_range(kind_number(k));
  }
  /// Ghost particles of all kinds.
  Index ghost_count() const;
  /// Rebuilds every column at a new layout: kind k gets owned[k] owned particles followed by
  /// ghosts[k] ghosts; new particle j takes the values of old particle from[j], or default values
  /// where from[j] < 0 (to be filled by ColumnBase::unpack). from.size() is the new total.
  void reassemble(const std::vector<Index>& owned, const std::vector<Index>& ghosts, std::span<const Index> from);
  /// Counts set_layout() and reassemble() calls: a system that keeps particle indices across
  /// steps (not only those of the sorted fluid range) knows they are stale when it changed.
  std::uint64_t layout_version() const { return layout_version_; }

  /// Reorders all columns inside [begin, begin + perm.size()); perm must lie inside one kind range.
  void permute(std::size_t begin, std::span<const Index> perm);

  const std::map<std::string, std::unique_ptr<ColumnBase>>& columns() const { return columns_; }
  std::map<std::string, std::unique_ptr<ColumnBase>>& columns() { return columns_; }

 private:
  template <class T>
  static Column<T>& typed(ColumnBase& c) {
    if (c.value_type() != typeid(T))
      throw std::logic_error("component '" + c.name + "' declared twice with different value types");
    return static_cast<Column<T>&>(c);
  }
  std::size_t size_ = 0;
  std::uint64_t layout_version_ = 0;
  std::vector<IndexRange> ranges_;
  std::vector<Index> ghosts_;  // ghosts at the end of each kind range
  std::vector<std::string> kind_names_;
  std::map<std::string, std::unique_ptr<ColumnBase>> columns_;
};

}  // namespace engine
