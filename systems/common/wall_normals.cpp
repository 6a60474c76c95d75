// SPDX-License-Identifier: MIT
#include "systems/common/wall_normals.hpp"

#include "engine/store/particle_store.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>
#include <unordered_set>

namespace systems::common {

using engine::Vec3;

namespace {
std::uint64_t pack(long i, long j, long k) {
  constexpr long bias = 1L << 20;  // +-1e6 lattice cells per axis
  return (static_cast<std::uint64_t>(i + bias) << 42) | (static_cast<std::uint64_t>(j + bias) << 21) |
         static_cast<std::uint64_t>(k + bias);
}
}  // namespace

void compute_wall_normals(const engine::BodyStore& bodies, std::span<const Vec3> position, std::span<const Vec3> body_offset,
                          std::span<const std::uint8_t> kind, double l0, int dimension, std::span<Vec3> normal,
                          std::span<std::uint8_t> face, std::span<Vec3> area) {
  std::fill(normal.begin(), normal.end(), Vec3::Zero());
  std::fill(area.begin(), area.end(), Vec3::Zero());
  std::fill(face.begin(), face.end(), std::uint8_t{0});
  const int face_count = dimension == 3 ? 13 : 5;
  for (const auto& b : bodies.bodies) {
    if (b.particles.empty()) continue;
    // Floes (free or held) and turning paddles are lattices in their own frame; tanks and
    // boxes in the world's.
    const auto first_kind = static_cast<systems::ParticleKind>(kind[engine::as_size(b.particles.front())]);
    const bool own_frame =
        b.turns() || first_kind == systems::ParticleKind::FloeWall || first_kind == systems::ParticleKind::FloeInner;
    auto coord = [&](engine::Index i) { return own_frame ? body_offset[engine::as_size(i)] : position[engine::as_size(i)]; };
    const Vec3 ref = coord(b.particles.front());
    auto cell = [&](engine::Index i) {
      const Vec3 c = (coord(i) - ref) / l0;
      return std::array<long, 3>{std::lround(c.x()), std::lround(c.y()), std::lround(c.z())};
    };
    std::unordered_set<std::uint64_t> occupied;
    occupied.reserve(b.particles.size() * 2);
    for (engine::Index i : b.particles) {
      const auto c = cell(i);
      occupied.insert(pack(c[0], c[1], c[2]));
    }
    for (engine::Index i : b.particles) {
      const auto k = static_cast<systems::ParticleKind>(kind[engine::as_size(i)]);
      if (k != systems::ParticleKind::Wall && k != systems::ParticleKind::FloeWall) continue;
      const auto c = cell(i);
      int count = 0;
      Vec3 sum = Vec3::Zero();
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = (dimension == 3 ? -1 : 0); dy <= (dimension == 3 ? 1 : 0); ++dy)
          for (long dz = -1; dz <= 1; ++dz) {
            const long r2 = dx * dx + dy * dy + dz * dz;
            if (r2 == 0 || r2 > 2) continue;
            if (!occupied.count(pack(c[0] + dx, c[1] + dy, c[2] + dz))) continue;
            ++count;
            sum += Vec3(static_cast<double>(dx), static_cast<double>(dy), static_cast<double>(dz));
          }
      const auto si = engine::as_size(i);
      if (sum.squaredNorm() > 0.0) normal[si] = -sum.normalized();
      for (int a = 0; a < 3; ++a) {
        if (dimension == 2 && a == 1) continue;
        std::array<long, 3> step{0, 0, 0};
        step[engine::as_size(a)] = 1;
        if (!occupied.count(pack(c[0] + step[0], c[1] + step[1], c[2] + step[2]))) area[si][a] += 1.0;
        if (!occupied.count(pack(c[0] - step[0], c[1] - step[1], c[2] - step[2]))) area[si][a] -= 1.0;
      }
      face[si] = count == face_count ? 1 : 0;
    }
  }
}

}  // namespace systems::common
