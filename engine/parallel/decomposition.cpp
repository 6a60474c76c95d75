// SPDX-License-Identifier: MIT
#include "engine/parallel/decomposition.hpp"

#include "engine/core/error.hpp"
#include "engine/store/resources.hpp"
#include "engine/system/system.hpp"

#include <climits>
#include <stdexcept>

namespace engine::parallel {

namespace {
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI call failed: ") + what);
}
int as_count(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX)) throw std::runtime_error("MPI reduction of more than INT_MAX values");
  return static_cast<int>(n);
}
}  // namespace

MpiCommunicator::MpiCommunicator(MPI_Comm comm) : comm_(comm) {
  check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(comm_, &ranks_), "MPI_Comm_size");
}

void MpiCommunicator::sum(std::span<double> values) const {
  if (values.empty()) return;
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), as_count(values.size()), MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
}

void MpiCommunicator::max(std::span<double> values) const {
  if (values.empty()) return;
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), as_count(values.size()), MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
}

std::vector<double> MpiCommunicator::gather(std::span<const double> mine) const {
  const int n = as_count(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(ranks_)), offsets(static_cast<std::size_t>(ranks_));
  check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_), "MPI_Allgather");
  std::size_t total = 0;
  for (int r = 0; r < ranks_; ++r) {
    offsets[static_cast<std::size_t>(r)] = as_count(total);
    total += static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]);
  }
  std::vector<double> all(total);
  check(MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm_),
        "MPI_Allgatherv");
  return all;
}

SlabDistribution::SlabDistribution(MPI_Comm comm, int axis, std::vector<double> weights)
    : comm_(comm), axis_(axis), weights_(std::move(weights)) {}

void SlabDistribution::prepare(ResourceStore& resources) {
  auto& d = resources.emplace<Decomposition>();
  d.comm = comm_.comm();
  d.weights = weights_;
}

void SlabDistribution::start(ParticleStore& store, ResourceStore& resources, const SceneInfo& scene) {
  auto& d = resources.get<Decomposition>();
  d.slabs.emplace(comm_.ranks(), axis_, scene.domain_min[axis_], scene.domain_max[axis_]);
  d.exchange.emplace(d.comm);
  d.slabs->balance(d.comm, store, d.weights);
  d.exchange->keep_own_slab(store, *d.slabs);
}

void Decomposition::save(StateSection& out) const {
  out.put("rebuilds", rebuilds), out.put("started", static_cast<std::uint8_t>(slabs && exchange));
  if (!slabs || !exchange) return;
  out.put_vector("cuts", slabs->cuts());
  auto halo = out.sub("halo");
  exchange->save(halo);
}

void Decomposition::load(const StateSection& in) {
  rebuilds = in.get<long>("rebuilds");
  if (!in.get<std::uint8_t>("started")) return;
  if (!slabs || !exchange) throw CheckpointError("it holds a decomposition; this run is on one process");
  std::vector<double> cuts;
  in.get_vector("cuts", cuts);
  slabs->restore_cuts(cuts);
  exchange->load(in.sub("halo"));
}

}  // namespace engine::parallel
