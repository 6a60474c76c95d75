// SPDX-License-Identifier: MIT
#include "engine/parallel/particle_exchange.hpp"

#include "engine/store/core_components.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace engine::parallel {

namespace {

constexpr int kMigrateTag = 701, kHaloTag = 702, kRefreshTag = 703;

void check_mpi(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(fmt::format("MPI call failed in {} (error {})", what, rc));
}

int as_message_count(std::size_t bytes) {
  // MPI counts are int; one message of 2 GiB is ~20 M particles of halo, far beyond a slab's.
  if (bytes > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error(fmt::format("particle exchange: one message of {} bytes exceeds MPI's 2^31-byte count", bytes));
  return static_cast<int>(bytes);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

const std::vector<Vec3>& positions(ParticleStore& store) {
  if (!store.has<Position>()) throw std::logic_error("particle exchange: the store has no position column");
  return store.column<Position>();
}

// Offsets of each column's value inside a record, and the record's size.
std::size_t record_layout(const std::vector<ColumnBase*>& cols, std::vector<std::size_t>& offset) {
  offset.clear();
  std::size_t bytes = 0;
  for (const auto* c : cols) {
    offset.push_back(bytes);
    bytes += c->value_size();
  }
  return bytes;
}

// Sends send[d] to every rank d and receives recv[s] from every rank s, posting only the
// non-empty ones (both sides know the sizes); returns when all are done.
void exchange_buffers(MPI_Comm comm, std::vector<std::vector<std::byte>>& send, std::vector<std::vector<std::byte>>& recv,
                      int tag, const char* what) {
  std::vector<MPI_Request> req;
  for (std::size_t s = 0; s < recv.size(); ++s)
    if (!recv[s].empty())
      check_mpi(MPI_Irecv(recv[s].data(), as_message_count(recv[s].size()), MPI_BYTE, static_cast<int>(s), tag, comm,
                          &req.emplace_back()),
                what);
  for (std::size_t d = 0; d < send.size(); ++d)
    if (!send[d].empty())
      check_mpi(MPI_Isend(send[d].data(), as_message_count(send[d].size()), MPI_BYTE, static_cast<int>(d), tag, comm,
                          &req.emplace_back()),
                what);
  check_mpi(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE), what);
}

}  // namespace

// --- SlabDecomposition --------------------------------------------------------------------------

SlabDecomposition::SlabDecomposition(int ranks, int axis, double lo, double hi) : axis_(axis), lo_(lo), hi_(hi) {
  if (ranks < 1) throw std::invalid_argument("SlabDecomposition: at least one rank");
  if (axis < 0 || axis > 2) throw std::invalid_argument("SlabDecomposition: axis 0, 1 or 2");
  if (!(hi > lo)) throw std::invalid_argument("SlabDecomposition: hi > lo");
  cuts_.resize(static_cast<std::size_t>(ranks) + 1);
  cuts_.front() = -std::numeric_limits<double>::infinity();
  cuts_.back() = std::numeric_limits<double>::infinity();
  for (int r = 1; r < ranks; ++r) cuts_[static_cast<std::size_t>(r)] = lo + (hi - lo) * r / ranks;
}

int SlabDecomposition::rank_of(const Vec3& x) const {
  // The first cut above x[axis] ends x's slab: upper_bound over the interior cuts.
  const auto it = std::upper_bound(cuts_.begin() + 1, cuts_.end() - 1, x[axis_]);
  return static_cast<int>(it - (cuts_.begin() + 1));
}

double SlabDecomposition::distance_to(const Vec3& x, int r) const {
  const double v = x[axis_];
  const double a = cuts_[static_cast<std::size_t>(r)], b = cuts_[static_cast<std::size_t>(r) + 1];
  if (v < a) return a - v;
  if (v >= b) return v - b;
  return 0.0;
}

void SlabDecomposition::balance(MPI_Comm comm, const ParticleStore& store, std::span<const double> weight, int bins) {
  if (ranks() == 1) return;
  if (bins < ranks()) throw std::invalid_argument("SlabDecomposition::balance: fewer bins than ranks");
  const auto nbins = static_cast<std::size_t>(bins);
  std::vector<double> hist(nbins, 0.0);
  const auto& col = store.columns().at(std::string(Position::kName));
  const auto* x = static_cast<const Vec3*>(col->data());
  const double scale = static_cast<double>(bins) / (hi_ - lo_);
  for (std::size_t k = 0; k < store.kind_count(); ++k) {
    const double w = weight.empty() ? 1.0 : weight[k];
    const auto r = store.owned_range(k);
    for (Index i = r.begin; i < r.end; ++i) {
      const double b = std::floor((x[as_size(i)][axis_] - lo_) * scale);
      const auto bin = static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(bins - 1)));
      hist[bin] += w;
    }
  }
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, hist.data(), bins, MPI_DOUBLE, MPI_SUM, comm), "balance");
  double total = 0.0;
  for (const double h : hist) total += h;
  if (!(total > 0.0)) return;
  // Cut r where the cumulative weight reaches r / ranks of the total, linearly inside its bin.
  double below = 0.0;
  std::size_t b = 0;
  for (int r = 1; r < ranks(); ++r) {
    const double target = total * r / ranks();
    while (b < nbins - 1 && below + hist[b] < target) below += hist[b++];
    const double frac = hist[b] > 0.0 ? std::clamp((target - below) / hist[b], 0.0, 1.0) : 0.0;
    cuts_[static_cast<std::size_t>(r)] = lo_ + (static_cast<double>(b) + frac) / scale;
  }
}

// --- ParticleExchange ---------------------------------------------------------------------------

ParticleExchange::ParticleExchange(MPI_Comm comm) : comm_(comm) {
  check_mpi(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
  check_mpi(MPI_Comm_size(comm_, &ranks_), "MPI_Comm_size");
}

std::vector<ColumnBase*> ParticleExchange::all_columns(ParticleStore& store) {
  std::vector<ColumnBase*> cols;
  std::string signature;
  for (auto& [name, col] : store.columns()) {  // a std::map: the same order on every rank
    cols.push_back(col.get());
    signature += fmt::format("{}:{};", name, col->value_size());
  }
  if (!columns_checked_) {
    // A rank with another column set would read every record shifted: refuse before sending.
    const auto h = static_cast<unsigned long long>(fnv1a(signature));
    unsigned long long lo = h, hi = h;
    check_mpi(MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, comm_), "column check");
    check_mpi(MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, comm_), "column check");
    if (lo != hi)
      throw std::logic_error(fmt::format("particle exchange: the ranks declare different columns (rank {}: {})", rank_, signature));
    columns_checked_ = true;
  }
  return cols;
}

std::vector<ColumnBase*> ParticleExchange::named_columns(ParticleStore& store, std::span<const std::string> names) {
  std::vector<ColumnBase*> cols;
  for (const auto& n : names) {
    const auto it = store.columns().find(n);
    if (it == store.columns().end()) throw std::logic_error("particle exchange: refresh of an undeclared column '" + n + "'");
    cols.push_back(it->second.get());
  }
  return cols;
}

void ParticleExchange::keep_own_slab(ParticleStore& store, const SlabDecomposition& slabs) {
  if (store.ghost_count() != 0) throw std::logic_error("keep_own_slab: the store already holds ghosts");
  const auto& x = positions(store);
  const auto kinds = store.kind_count();
  std::vector<Index> owned(kinds, 0), ghosts(kinds, 0), from;
  for (std::size_t k = 0; k < kinds; ++k) {
    const auto r = store.range(k);
    for (Index i = r.begin; i < r.end; ++i)
      if (slabs.rank_of(x[as_size(i)]) == rank_) {
        from.push_back(i);
        ++owned[k];
      }
  }
  store.reassemble(owned, ghosts, from);
  forget_halo();
}

void ParticleExchange::forget_halo() {
  halo_send_.assign(as_size(ranks_), {});
  halo_recv_.clear();
  halo_recv_count_.assign(as_size(ranks_), 0);
}

void ParticleExchange::migrate(ParticleStore& store, const SlabDecomposition& slabs) {
  const auto cols = all_columns(store);
  std::vector<std::size_t> offset;
  const std::size_t record = record_layout(cols, offset);
  const auto& x = positions(store);
  const auto kinds = store.kind_count();
  const auto P = as_size(ranks_);
  std::vector<std::vector<Index>> kept(kinds), leave(P);
  std::vector<int> send_count(P * kinds, 0), recv_count(P * kinds, 0);
  for (std::size_t k = 0; k < kinds; ++k) {  // owned only: the ghosts are dropped
    const auto r = store.owned_range(k);
    for (Index i = r.begin; i < r.end; ++i) {
      const int d = slabs.rank_of(x[as_size(i)]);
      if (d == rank_) {
        kept[k].push_back(i);
      } else {
        leave[as_size(d)].push_back(i);
        ++send_count[as_size(d) * kinds + k];
      }
    }
  }
  check_mpi(MPI_Alltoall(send_count.data(), static_cast<int>(kinds), MPI_INT, recv_count.data(), static_cast<int>(kinds),
                         MPI_INT, comm_),
            "migrate counts");
  std::vector<std::vector<std::byte>> send(P), recv(P);
  for (std::size_t d = 0; d < P; ++d) {
    send[d].resize(leave[d].size() * record);
    for (std::size_t c = 0; c < cols.size(); ++c) cols[c]->pack(leave[d], send[d].data(), record, offset[c]);
    std::size_t n = 0;
    for (std::size_t k = 0; k < kinds; ++k) n += as_size(recv_count[d * kinds + k]);
    recv[d].resize(n * record);
  }
  exchange_buffers(comm_, send, recv, kMigrateTag, "migrate");

  // New layout, kind by kind: the particles kept in their order, then those received by source.
  std::vector<Index> owned(kinds, 0), ghosts(kinds, 0), from;
  std::vector<std::size_t> begin(kinds, 0);
  stats_.migrated_in = 0;
  for (std::size_t k = 0; k < kinds; ++k) {
    begin[k] = from.size();
    from.insert(from.end(), kept[k].begin(), kept[k].end());
    Index in = 0;
    for (std::size_t s = 0; s < P; ++s) in += recv_count[s * kinds + k];
    from.insert(from.end(), as_size(in), Index{-1});
    owned[k] = static_cast<Index>(kept[k].size()) + in;
    stats_.migrated_in += in;
  }
  store.reassemble(owned, ghosts, from);
  for (std::size_t k = 0; k < kinds; ++k) {
    std::size_t first = begin[k] + kept[k].size();
    for (std::size_t s = 0; s < P; ++s) {
      const auto n = as_size(recv_count[s * kinds + k]);
      if (n == 0) continue;
      // Source s's records are kind by kind: skip its records of the kinds before k.
      std::size_t skip = 0;
      for (std::size_t j = 0; j < k; ++j) skip += as_size(recv_count[s * kinds + j]);
      for (std::size_t c = 0; c < cols.size(); ++c)
        cols[c]->unpack(first, n, recv[s].data() + skip * record, record, offset[c]);
      first += n;
    }
  }
  stats_.migrated_out = 0;
  for (const auto& l : leave) stats_.migrated_out += static_cast<Index>(l.size());
  stats_.record_bytes = record;
  forget_halo();
}

void ParticleExchange::build_halo(ParticleStore& store, const SlabDecomposition& slabs, double width) {
  if (store.ghost_count() != 0) throw std::logic_error("build_halo: the store already holds ghosts (migrate first)");
  const auto cols = all_columns(store);
  std::vector<std::size_t> offset;
  const std::size_t record = record_layout(cols, offset);
  const auto& x = positions(store);
  const auto kinds = store.kind_count();
  const auto P = as_size(ranks_);
  halo_send_.assign(P, {});
  std::vector<int> send_count(P * kinds, 0), recv_count(P * kinds, 0);
  for (std::size_t k = 0; k < kinds; ++k) {
    const auto r = store.owned_range(k);
    for (Index i = r.begin; i < r.end; ++i) {
      const auto& xi = x[as_size(i)];
      // Slabs are ordered along the axis: the ranks within reach are a run on each side.
      for (int d = rank_ - 1; d >= 0 && slabs.distance_to(xi, d) < width; --d) {
        halo_send_[as_size(d)].push_back(i);
        ++send_count[as_size(d) * kinds + k];
      }
      for (int d = rank_ + 1; d < ranks_ && slabs.distance_to(xi, d) < width; ++d) {
        halo_send_[as_size(d)].push_back(i);
        ++send_count[as_size(d) * kinds + k];
      }
    }
  }
  // Each list is in index order, so kind by kind: the receiver puts each kind's ghosts in its
  // own range.
  check_mpi(MPI_Alltoall(send_count.data(), static_cast<int>(kinds), MPI_INT, recv_count.data(), static_cast<int>(kinds),
                         MPI_INT, comm_),
            "halo counts");
  std::vector<std::vector<std::byte>> send(P), recv(P);
  halo_recv_count_.assign(P, 0);
  for (std::size_t d = 0; d < P; ++d) {
    send[d].resize(halo_send_[d].size() * record);
    for (std::size_t c = 0; c < cols.size(); ++c) cols[c]->pack(halo_send_[d], send[d].data(), record, offset[c]);
    for (std::size_t k = 0; k < kinds; ++k) halo_recv_count_[d] += as_size(recv_count[d * kinds + k]);
    recv[d].resize(halo_recv_count_[d] * record);
  }
  exchange_buffers(comm_, send, recv, kHaloTag, "halo");

  std::vector<Index> owned(kinds, 0), ghosts(kinds, 0), from;
  std::vector<std::size_t> ghost_begin(kinds, 0);
  for (std::size_t k = 0; k < kinds; ++k) {
    const auto r = store.owned_range(k);
    for (Index i = r.begin; i < r.end; ++i) from.push_back(i);
    owned[k] = r.size();
    ghost_begin[k] = from.size();
    for (std::size_t s = 0; s < P; ++s) ghosts[k] += recv_count[s * kinds + k];
    from.insert(from.end(), as_size(ghosts[k]), Index{-1});
  }
  store.reassemble(owned, ghosts, from);
  // The ghosts of the kinds before k moved kind k's owned particles up: renumber what was sent.
  for (auto& list : halo_send_) {
    std::size_t k = 0;
    Index shift = 0;
    Index old_begin_next = owned[0];  // start of kind k + 1 before the ghosts went in
    for (auto& i : list) {
      while (i >= old_begin_next) {
        shift += ghosts[k];
        ++k;
        old_begin_next += owned[k];
      }
      i += shift;
    }
  }
  halo_recv_.clear();
  std::vector<std::size_t> filled(kinds, 0);  // ghosts of each kind placed so far
  for (std::size_t s = 0; s < P; ++s) {
    std::size_t rec = 0;
    for (std::size_t k = 0; k < kinds; ++k) {
      const auto n = as_size(recv_count[s * kinds + k]);
      if (n == 0) continue;
      const std::size_t first = ghost_begin[k] + filled[k];
      for (std::size_t c = 0; c < cols.size(); ++c) cols[c]->unpack(first, n, recv[s].data() + rec * record, record, offset[c]);
      halo_recv_.push_back({static_cast<int>(s), first, n});
      filled[k] += n;
      rec += n;
    }
  }
  stats_.ghosts_in = store.ghost_count();
  stats_.ghosts_out = 0;
  stats_.halo_neighbours = 0;
  for (std::size_t d = 0; d < P; ++d) {
    stats_.ghosts_out += static_cast<Index>(halo_send_[d].size());
    if (!halo_send_[d].empty() || halo_recv_count_[d] != 0) ++stats_.halo_neighbours;
  }
  stats_.record_bytes = record;
}

void ParticleExchange::refresh(ParticleStore& store, std::span<const std::string> columns) {
  const auto cols = named_columns(store, columns);
  std::vector<std::size_t> offset;
  const std::size_t record = record_layout(cols, offset);
  const auto P = as_size(ranks_);
  if (halo_send_.size() != P) return;  // no halo built yet: nothing to refresh
  for (const auto& run : halo_recv_)
    if (run.first + run.count > store.size() || as_size(run.from) >= P)
      throw std::logic_error(fmt::format("ParticleExchange::refresh: ghosts {}..{} from rank {} lie outside the store of {} particles",
                                         run.first, run.first + run.count, run.from, store.size()));
  std::vector<std::vector<std::byte>> send(P), recv(P);
  for (std::size_t r = 0; r < P; ++r) {
    recv[r].resize(halo_recv_count_[r] * record);
    send[r].resize(halo_send_[r].size() * record);
    for (std::size_t c = 0; c < cols.size(); ++c) cols[c]->pack(halo_send_[r], send[r].data(), record, offset[c]);
  }
  exchange_buffers(comm_, send, recv, kRefreshTag, "refresh");
  std::vector<std::size_t> consumed(P, 0);
  for (const auto& run : halo_recv_) {
    const auto s = as_size(run.from);
    for (std::size_t c = 0; c < cols.size(); ++c)
      cols[c]->unpack(run.first, run.count, recv[s].data() + consumed[s] * record, record, offset[c]);
    consumed[s] += run.count;
  }
}

void SlabDecomposition::restore_cuts(const std::vector<double>& cuts) {
  if (cuts.size() != cuts_.size())
    throw CheckpointError(fmt::format("its decomposition has {} slabs; this run has {} ranks", cuts.size() - 1, ranks()));
  for (std::size_t r = 1; r < cuts.size(); ++r)
    if (!(cuts[r] >= cuts[r - 1])) throw CheckpointError("its slab cuts are not in order (damaged)");
  cuts_ = cuts;
}

void ParticleExchange::save(StateSection& out) const {
  out.put("ranks", ranks_);
  std::vector<Index> send_counts, send;
  for (const auto& list : halo_send_) send_counts.push_back(static_cast<Index>(list.size())), send.insert(send.end(), list.begin(), list.end());
  out.put_vector("send_counts", send_counts), out.put_vector("send", send);
  std::vector<std::uint64_t> runs;
  for (const auto& r : halo_recv_) runs.insert(runs.end(), {static_cast<std::uint64_t>(r.from), r.first, r.count});
  out.put_vector("recv_runs", runs), out.put_vector("recv_counts", halo_recv_count_);
  out.put("stats", stats_);
}

void ParticleExchange::load(const StateSection& in) {
  if (in.get<int>("ranks") != ranks_)
    throw CheckpointError(fmt::format("its halo was built on {} ranks; this run has {}", in.get<int>("ranks"), ranks_));
  std::vector<Index> send_counts, send;
  in.get_vector("send_counts", send_counts), in.get_vector("send", send);
  std::vector<std::uint64_t> runs;
  in.get_vector("recv_runs", runs), in.get_vector("recv_counts", halo_recv_count_);
  std::size_t total = 0;
  for (Index n : send_counts) total += as_size(n);
  if ((!send_counts.empty() && send_counts.size() != as_size(ranks_)) || total != send.size() || runs.size() % 3 != 0 ||
      (!halo_recv_count_.empty() && halo_recv_count_.size() != as_size(ranks_)))
    throw CheckpointError("its halo lists are inconsistent (damaged)");
  halo_send_.assign(send_counts.size(), {});
  for (std::size_t r = 0, at = 0; r < send_counts.size(); ++r) {
    halo_send_[r].assign(send.begin() + static_cast<std::ptrdiff_t>(at), send.begin() + static_cast<std::ptrdiff_t>(at + as_size(send_counts[r])));
    at += as_size(send_counts[r]);
  }
  halo_recv_.clear();
  for (std::size_t i = 0; i < runs.size(); i += 3)
    halo_recv_.push_back({static_cast<int>(runs[i]), static_cast<std::size_t>(runs[i + 1]), static_cast<std::size_t>(runs[i + 2])});
  stats_ = in.get<ExchangeStats>("stats");
}

}  // namespace engine::parallel
