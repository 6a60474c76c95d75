// SPDX-License-Identifier: MIT
#pragma once
/// @file A vector whose new elements are left uninitialised.
///
/// `std::vector<T>::resize` writes every new element (zeroes for an int), so a buffer reserved
/// for the worst case becomes resident memory at once. With this allocator `resize` only asks
/// for the address space: a block of 1 MiB or more is mapped directly, and the kernel gives a
/// page memory the first time something is written to it. The pair rows (PairRowLayout)
/// reserve room for every chunk of rows and fill each from its start; the untouched tail of a
/// chunk's room costs nothing. Such a block is mapped with 4 KiB pages (MADV_NOHUGEPAGE): floe
/// runs with transparent huge pages for malloc (main.cpp), and one write into a 2 MiB huge
/// page would make the whole of it resident, rooms included. The rows are read in order, so
/// small pages cost them few TLB misses.
/// Only for trivially copyable T, and an element must be written before it is read.
#include <sys/mman.h>

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace engine {

template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  static_assert(std::is_trivially_copyable_v<T>, "only for trivially copyable elements");
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  static constexpr std::size_t kMappedBytes = std::size_t{1} << 20;
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kMappedBytes) return std::allocator<T>::allocate(n);
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
#ifdef MADV_NOHUGEPAGE
    ::madvise(p, bytes, MADV_NOHUGEPAGE);  // advice only: without it the rooms may be resident
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kMappedBytes) return std::allocator<T>::deallocate(p, n);
    ::munmap(p, bytes);
  }
  /// Default-initialisation: no write for a trivial type (value-initialisation would zero it).
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  friend bool operator==(const DefaultInitAllocator&, const DefaultInitAllocator&) noexcept { return true; }
};

template <class T>
using UninitialisedVector = std::vector<T, DefaultInitAllocator<T>>;

/// Makes `v` hold `size` uninitialised elements in a fresh block: what it held is dropped first,
/// so growing copies nothing (a plain resize would move the old elements and touch every page).
template <class T>
void reallocate_uninitialised(UninitialisedVector<T>& v, std::size_t size) {
  if (v.size() == size) return;
  UninitialisedVector<T>().swap(v);
  v.resize(size);
}

}  // namespace engine
