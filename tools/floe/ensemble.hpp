// SPDX-License-Identifier: MIT
#pragma once
/// @file `floe ensemble`: N members of a scene, each a plain `floe run` of the scene with the
/// perturbations its `[ensemble]` table declares (engine/ensemble/ensemble_spec.hpp), J at a time.
///
///     DIR/member_000/ ...      each a normal run folder, + member.json (its seed, index, --set)
///     DIR/member_000.log       what the member printed
///     DIR/member_000.plan.json member.json's text, written before the member starts
///     DIR/ensemble.csv         one row per member: status, the sampled numbers, the observables
///     DIR/ensemble.json        per observable: n, mean, sd, min, max, q10, q50, q90
///
/// Every bound is proven before any member runs: the scene is built at the ends of each entry's
/// range (and with each pair of rows moving towards each other), and every member's own scene is
/// built; a refusal is an input error (exit 2) naming the entry. Running the same command again
/// keeps the members that finished with the same values, resumes those that were stopped from
/// their checkpoints, and runs the others.
#include "engine/registry/registry.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace floe_cli {

struct EnsembleOptions {
  std::string scene, out_dir;
  std::vector<std::string> overrides;  ///< --set for every member, before its own
  std::optional<long> members;
  std::optional<std::uint64_t> seed;
  int jobs = 0;     ///< members at a time (0: one per two cores)
  std::vector<std::string> only;  ///< --only: vary these keys alone (a one-at-a-time sensitivity)
  bool dry_run = false;           ///< prove the bounds and print the members' --set lists; run nothing
  bool quiet = false;
  std::string argv0;  ///< how floe was started: finds the executable where /proc cannot
};

/// Returns the process exit code: 0 every member done, 1 a member failed (numerically or a
/// write), 2 input error (nothing run), 130 interrupted.
int run_ensemble(const EnsembleOptions& opt, const engine::SystemRegistry& registry);

/// Stops launching members and waits for the running ones (they stop themselves on the same
/// signal, writing a checkpoint); safe from a signal handler.
void request_ensemble_stop();

}  // namespace floe_cli
