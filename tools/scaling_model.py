#!/usr/bin/env python3
"""Cost model of one floe step on many nodes, from what was measured on one (docs/scaling.md).

    tools/scaling_model.py                  # the table of docs/scaling.md (1e8 particles, 16-256 nodes)
    tools/scaling_model.py --particles 1e7 --nodes 4 8 16 --cores 32

Every input is a named constant below with where it comes from: a measurement of this
repository (bench/README.md, `floe decompose`, the MPI test) or a stated assumption about the
cluster. The model is deliberately simple — compute divided over cores, halo traffic over a
bandwidth, every message set and reduction at a latency — so that each term can be checked
against a measurement once the distributed step exists.
"""
import argparse
import math

# --- measured on the 2-core development machine (AMD EPYC VM), single process ---------------
CORE_US_PER_PARTICLE_STEP = 1.82   # paper_case1_3d at 2 mm, in the flow (bench/README.md)
PPE_ITERATIONS = 17.7              # AMG-PCG iterations a step at 2 mm (mean over the flow)
UNKNOWN_FRACTION = 0.43            # PPE unknowns per particle (402k of 934k at 2 mm)
AMG_LEVELS_AT_4E5 = 7              # levels of the hierarchy at 402k unknowns
RECORD_BYTES = 243                 # one particle with all its columns (`floe decompose`)
HALO_LAYERS = 3.75                 # halo width / l0: 1.5 cut-offs (r_e + skin = 2.5 l0; the wet-wall test reads whole cells: docs/scaling.md section 4)
IMBALANCE = 1.05                   # heaviest rank / mean: 1.013-1.06 on 2-8 slabs (`floe decompose`, t = 0)
REBUILDS_PER_STEP = 0.99           # neighbour rebuilds a step at 2 mm (diagnostics.csv)
# Columns refreshed on the ghosts between operators, bytes a ghost a step (the design of the
# distributed step, engine/parallel/README.md): position + velocity after the prediction and after the
# correction (2 x 48), number density (8), free-surface flag (1), pressure (8), the PPE's
# global unknown number (4).
REFRESH_BYTES_PER_GHOST = 2 * 48 + 8 + 1 + 8 + 4

# --- assumed about the cluster ---------------------------------------------------------------
LATENCY_S = 2.0e-6                 # one MPI message end to end, InfiniBand HDR/EDR class
MESSAGE_OVERHEAD_S = 0.4e-6        # each further message of a set posted at once (LogP's o)
BANDWIDTH_B_PER_S = 12.0e9         # per node, one 100 Gb/s port, both directions overlapped
NEIGHBOURS = 26                    # a brick's faces, edges and corners (RCB / 3D grid of bricks)
EXCHANGES_PER_AMG_LEVEL = 4        # pre- and post-smoothing sweeps, residual, restriction/prolongation
SETUP_COST_IN_SOLVES = 3.0         # hypre's setup communication, in units of one PCG iteration's


def ghost_fraction(particles_per_rank):
    """Ghosts per owned particle of a cube-like brick of n particles: a shell HALO_LAYERS thick.

    Checked on slabs (one cut, two sides) when the halo was 2.5 l0: ghosts = 2 x 2.5 layers x the particles of one layer;
    `floe decompose` at 5 mm on 8 ranks measured 6950 ghosts for a slab of 6950 particles and
    4.98 layers (1396 a layer): the formula gives 6980.
    """
    side = particles_per_rank ** (1.0 / 3.0)
    return (1.0 + 2.0 * HALO_LAYERS / side) ** 3 - 1.0


def step_cost(particles, nodes, cores):
    n = particles / nodes
    compute = n * CORE_US_PER_PARTICLE_STEP * 1e-6 / cores * (IMBALANCE if nodes > 1 else 1.0)
    if nodes == 1:
        return dict(n=n, compute=compute, g=0.0, halo=0.0, ppe=0.0, reductions=0.0, total=compute,
                    levels=AMG_LEVELS_AT_4E5, halo_mb=0.0)
    # A set of messages to every halo neighbour, posted together and waited for once.
    message_set = LATENCY_S + NEIGHBOURS * MESSAGE_OVERHEAD_S
    g = ghost_fraction(n)
    ghosts = g * n
    # The halo is rebuilt with every neighbour rebuild (all columns), refreshed between operators.
    halo_bytes = ghosts * (REBUILDS_PER_STEP * RECORD_BYTES + REFRESH_BYTES_PER_GHOST)
    halo_sets = 6 + REBUILDS_PER_STEP * 2  # refreshes + migration and halo build
    halo = halo_bytes / BANDWIDTH_B_PER_S + halo_sets * message_set
    # The PPE: per PCG iteration one SpMV exchange, a V-cycle's exchanges, two all-reduces.
    unknowns = particles * UNKNOWN_FRACTION
    levels = AMG_LEVELS_AT_4E5 + max(0.0, math.log(unknowns / 4.0e5, 8.0))
    allreduce = 2.0 * LATENCY_S * math.log2(max(nodes, 2))
    ghost_unknowns = g * n * UNKNOWN_FRACTION
    per_iteration = ((1 + EXCHANGES_PER_AMG_LEVEL * levels) * message_set + 2 * allreduce
                     + 2 * ghost_unknowns * 8.0 / BANDWIDTH_B_PER_S)
    ppe = per_iteration * (PPE_ITERATIONS + SETUP_COST_IN_SOLVES)
    reductions = 6 * allreduce  # time step, body forces, observables, rebuild vote, diagnostics
    total = compute + halo + ppe + reductions
    return dict(n=n, compute=compute, g=g, halo=halo, ppe=ppe, reductions=reductions, total=total,
                levels=levels, halo_mb=halo_bytes / 1e6)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=float, default=1e8)
    ap.add_argument("--nodes", type=int, nargs="+", default=[16, 32, 64, 128, 256])
    ap.add_argument("--cores", type=int, default=64, help="cores a node (one rank a node, threads inside)")
    ap.add_argument("--steps", type=float, default=62500, help="steps of the run (10 s at dt = 1.6e-4 s)")
    a = ap.parse_args()
    print(f"{a.particles:.3g} particles, {a.cores} cores a node, {a.steps:.0f} steps\n")
    print("| nodes | particles a node | ghosts / owned | halo MB a step | compute ms | halo ms | PPE comm ms "
          "| reductions ms | step ms | efficiency | run h |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for p in a.nodes:
        c = step_cost(a.particles, p, a.cores)
        ideal = a.particles * CORE_US_PER_PARTICLE_STEP * 1e-6 / (a.cores * p)
        eff = ideal / c["total"]
        print(f"| {p} | {c['n']:.3g} | {c['g']:.3f} | {c['halo_mb']:.0f} | {c['compute'] * 1e3:.1f} | "
              f"{c['halo'] * 1e3:.1f} | {c['ppe'] * 1e3:.1f} | {c['reductions'] * 1e3:.2f} | {c['total'] * 1e3:.1f} | "
              f"{eff:.2f} | {c['total'] * a.steps / 3600:.2f} |")


if __name__ == "__main__":
    main()
