#!/usr/bin/env python3
"""The time per step of a distributed run projected from measured halo volumes and a stated
network model (docs/scaling.md). Reads the JSON of bench_decomposition:

  build/bench/bench_decomposition --benchmark_format=json > decomposition.json
  bench/scaling_model.py decomposition.json

1. Halo volume: a rank's halo is a shell one cell (2h + skin, W = 2.7 dx with h = 1.3 dx and
   the default skin) thick around its piece. For a piece deep inside a large scene, taken as a
   cube of own particles, halo = (own^(1/3) + 2 W)^3 - own. The measured MARIN halos (printed
   first, as the ratio measured / cube shell) are below it: there the pieces end at walls and at
   the free surface, where nothing is received.
2. Compute: own particles / (rate per core), the rate of the whole symplectic step measured on
   one core of this machine (docs/performance.md).
3. Communication per step, symplectic in float: 128 bytes per halo copy (3 refreshes of 28, the
   redistribution's 40, the plan's 4), E = 6 exchanges, R = 7 reductions; latency alpha,
   bandwidth B per rank; a reduction costs alpha * log2(P). An exchange is two rounds (the
   counts, then the records). The code's exchange is point-to-point messages to the k peers
   (Communicator::exchange with the halo routes' peers): alpha + k * o a round (o: the cost of
   one more message), and the migration's agreement that no particle went past the peers is
   an 8th reduction. The all-to-all exchange the code had before (MPI_Alltoall of the counts,
   MPI_Alltoallv of the records) costs alpha + P * o a round, whatever the neighbours.
"""
import json
import math
import sys

RATE_PER_CORE = 1.7e6  # particle-steps/s, whole symplectic step, float (performance.md)
ALPHA = 2e-6           # s, MPI latency between nodes (InfiniBand class)
OVERHEAD = 0.5e-6      # s, each further message of an exchange
BANDWIDTH = 1e9        # bytes/s per rank (a 100 Gb/s link shared by about 12 ranks)
BYTES_PER_COPY = 128
EXCHANGES, ROUNDS, REDUCTIONS, NEIGHBOURS = 6, 2, 7, 26

runs = json.load(open(sys.argv[1]))["benchmarks"]
CELL = 2.7  # cell edge in dx


def shell(own):
    return (own ** (1 / 3) + 2 * CELL) ** 3 - own


print("measured MARIN halo / cube shell, by mean own particles per rank:")
for r in runs:
    print(f"  {r['name']}: own {r['own_mean']:.0f}, halo {r['halo_mean']:.0f}, "
          f"ratio {r['halo_mean'] / shell(r['own_mean']):.2f}")
print()
print("| N | ranks | own per rank | halo per rank | compute ms | halo bytes | neighbour exchange ms"
      " | all-to-all exchange ms | step ms (neighbour) | efficiency (neighbour) | step ms (all-to-all) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for n in (1e7, 1e9):
    for p in (64, 256, 1024, 4096):
        own = n / p
        halo = shell(own)
        compute = own / RATE_PER_CORE
        data = BYTES_PER_COPY * halo
        reduction = ALPHA * math.log2(p)
        neighbour = (EXCHANGES * ROUNDS * (ALPHA + NEIGHBOURS * OVERHEAD) + data / BANDWIDTH
                     + (REDUCTIONS + 1) * reduction)
        alltoall = (EXCHANGES * ROUNDS * (ALPHA + p * OVERHEAD) + data / BANDWIDTH
                    + REDUCTIONS * reduction)
        step_n, step_a = compute + neighbour, compute + alltoall
        print(f"| {n:.0e} | {p} | {own:.3g} | {halo:.3g} | {1e3 * compute:.3g} | {data / 1e6:.2g} MB "
              f"| {1e3 * neighbour:.3g} | {1e3 * alltoall:.3g} | {1e3 * step_n:.3g} "
              f"| {compute / step_n:.0%} | {1e3 * step_a:.3g} |")
