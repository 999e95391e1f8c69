#!/usr/bin/env python3
"""Projected step time of fix bloodlb/fluid on many cores, from the measured kernel rate and the
halo bytes each rank exchanges.

Model (one step, bulk-synchronous, as the fix runs today: sweep, then the halo exchange one
dimension after the other):

  t_step(P) = t_sweep + sum over split dimensions d of (alpha + bytes_d / beta)

* t_sweep = nodes_per_rank * bytes_per_update / min(bw_core, bw_socket / cores_per_socket):
  the sweep streams its populations and runs at a measured fraction of the memory bandwidth a core
  gets, which falls once the cores of a socket share its memory channels.
* bytes_d: the populations that cross a face (5 of the 19 D3Q19 velocities point across a face),
  8 bytes each in FP64, over the face including the halo layers of the dimensions exchanged
  before it (x, then y, then z), sent both ways; the sheared y boundary is one more message when
  x is split (the image rows span two x-ranks).
* alpha, beta: message latency and bandwidth; inside a node (shared memory) and between nodes
  (network) they differ, and a face goes over the network when its neighbour is on another node.

The processor grid is chosen as LAMMPS does for a brick (the factorisation with the least
surface). Everything here is arithmetic on stated assumptions; `--check` compares the model with
the 1 vs 2 rank runs of the fluid benchmark (build/bench/fluid.csv).
"""
import argparse
import csv
import math
import sys

Q_CROSS = 5             # D3Q19 populations crossing a face
BYTES_PER_UPDATE = 2 * 19 * 8    # read + write of every population in FP64 (the roofline's)


def factorisations(P):
    for px in range(1, P + 1):
        if P % px:
            continue
        for py in range(1, P // px + 1):
            if (P // px) % py:
                continue
            yield px, py, P // px // py


def processor_grid(N, P):
    """LAMMPS's choice for a brick: the grid minimising the area of the sub-domain faces."""
    best, best_area = None, math.inf
    for g in factorisations(P):
        if any(g[d] > N[d] for d in range(3)):
            continue
        n = [N[d] / g[d] for d in range(3)]
        area = n[0] * n[1] + n[1] * n[2] + n[0] * n[2]
        if area < best_area - 1e-9:
            best, best_area = g, area
    if best is None:
        raise ValueError(f"{P} ranks cannot split a {N[0]}x{N[1]}x{N[2]} lattice")
    return best


def halo_faces(N, grid):
    """Bytes one rank sends across each face of a split dimension per step (largest sub-domain).

    As core/lattice.cpp's face_ranges: the halo is filled y first, then x, then z, and a face
    spans the halo layers of the dimensions filled before it (the y face spans the x halo only
    when x is not split, because then the sweep writes the x halo itself)."""
    n = [math.ceil(N[d] / grid[d]) for d in range(3)]
    faces = {}
    if grid[1] > 1:
        faces[1] = (n[0] + (2 if grid[0] == 1 else 0)) * n[2]
    if grid[0] > 1:
        faces[0] = (n[1] + 2) * n[2]
    if grid[2] > 1:
        faces[2] = (n[0] + 2) * (n[1] + 2)
    return {d: Q_CROSS * 8 * a for d, a in faces.items()}


def step_time(N, P, rate_core, *, cores_per_node=32, bw_core=None, bw_node=None,
              alpha_shm=1e-6, beta_shm=10e9, alpha_net=2e-6, beta_net=12.5e9, grid=None):
    """Seconds per step. rate_core: measured node updates per second of one rank alone."""
    grid = grid or processor_grid(N, P)
    nodes = math.prod(math.ceil(N[d] / grid[d]) for d in range(3))
    rate = rate_core
    if bw_core and bw_node:
        active = min(P, cores_per_node)
        # memory bandwidth per core once the node's cores share it
        rate = rate_core * min(1.0, bw_node / active / bw_core)
    t_sweep = nodes / rate
    t_comm = 0.0
    split = [d for d in range(3) if grid[d] > 1]
    ranks_per_node = min(P, cores_per_node)
    for d, size in halo_faces(N, grid).items():
        # ranks are numbered x fastest, so the outermost split dimension is the one whose
        # neighbours sit on other nodes; its ranks share the node's network link
        net = P > cores_per_node and d == split[-1]
        a, b = (alpha_net, beta_net / ranks_per_node) if net else (alpha_shm, beta_shm)
        # both directions at once (full duplex), then wait: one latency per dimension
        t_comm += a + size / b
        if d == 1 and grid[0] > 1:
            t_comm += a    # the sheared boundary's image rows come from a second x-rank
    return {"P": P, "grid": grid, "nodes_per_rank": nodes, "t_sweep": t_sweep, "t_comm": t_comm,
            "t_step": t_sweep + t_comm}


def project(args):
    base = tuple(args.box)
    big = tuple(round(n * 10 ** (1 / 3)) for n in base)
    kw = dict(cores_per_node=args.cores_per_node, bw_core=args.bw_core * 1e9, bw_node=args.bw_node * 1e9,
              alpha_shm=args.alpha_shm * 1e-6, beta_shm=args.beta_shm * 1e9,
              alpha_net=args.alpha_net * 1e-6, beta_net=args.beta_net * 1e9)
    rate = args.mlups_core * 1e6
    print(f"assumptions: {args.mlups_core} MLUPS on one core at {args.bw_core} GB/s, {args.bw_node} GB/s "
          f"per node of {args.cores_per_node} cores, shared memory {args.alpha_shm} us + "
          f"{args.beta_shm} GB/s, network {args.alpha_net} us + {args.beta_net} GB/s")
    print("case,box,P,grid,nodes_per_rank,t_sweep_ms,t_comm_ms,t_step_ms,speedup,efficiency")
    for name, N in (("strong-paper", base), ("strong-10x", big)):
        t1 = step_time(N, 1, rate, **kw)["t_step"]
        for P in args.cores:
            r = step_time(N, P, rate, **kw)
            print(f"{name},{'x'.join(map(str, N))},{P},{'x'.join(map(str, r['grid']))},{r['nodes_per_rank']},"
                  f"{r['t_sweep'] * 1e3:.4g},{r['t_comm'] * 1e3:.4g},{r['t_step'] * 1e3:.4g},"
                  f"{t1 / r['t_step']:.4g},{t1 / r['t_step'] / P:.3f}")
    # weak scaling: the paper's box per core-group of cores_per_node cores
    t1 = step_time(base, 1, rate, **kw)["t_step"]
    for P in args.cores:
        s = round(P ** (1 / 3))
        if s ** 3 != P:
            continue
        N = tuple(n * s for n in base)
        r = step_time(N, P, rate, **kw)
        print(f"weak,{'x'.join(map(str, N))},{P},{'x'.join(map(str, r['grid']))},{r['nodes_per_rank']},"
              f"{r['t_sweep'] * 1e3:.4g},{r['t_comm'] * 1e3:.4g},{r['t_step'] * 1e3:.4g},,"
              f"{t1 / r['t_step']:.3f}")


def check(args):
    """The model against the benchmark's 1 vs 2 rank runs on this machine."""
    rows = list(csv.DictReader(open(args.check)))
    by = {(int(r["nx"]), int(r["ny"]), int(r["nz"]), int(r["ranks"]), r["case"]): r for r in rows}
    ok = True
    for (nx, ny, nz, ranks, case), r in sorted(by.items()):
        if ranks != 2:
            continue
        one = [v for (a, b, c, p, _), v in by.items() if (a, b, c, p) == (nx, ny, nz, 1)]
        if not one:
            continue
        one = one[0]
        rate1 = float(one["mlups"]) * 1e6
        bw1, bw2 = float(one["copy_bandwidth_GBs"]), float(r["copy_bandwidth_GBs"])
        grid = None
        if "grid" in r and r["grid"]:
            grid = tuple(int(g) for g in r["grid"].split("x"))
        m = step_time((nx, ny, nz), 2, rate1, cores_per_node=2, bw_core=bw1 * 1e9, bw_node=bw2 * 1e9,
                      alpha_shm=args.alpha_shm * 1e-6, beta_shm=bw2 * 1e9 / 2, grid=grid)
        measured = nx * ny * nz / (float(r["mlups"]) * 1e6)
        ratio = m["t_step"] / measured
        print(f"check {case}: model {m['t_step'] * 1e3:.3f} ms (sweep {m['t_sweep'] * 1e3:.3f}, "
              f"comm {m['t_comm'] * 1e3:.3f}) measured {measured * 1e3:.3f} ms, model/measured {ratio:.2f}")
        ok &= 0.5 < ratio < 2.0
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--box", type=int, nargs=3, default=[128, 128, 80], help="lattice nodes (default: the paper's)")
    ap.add_argument("--cores", type=int, nargs="+", default=[1, 2, 8, 32, 256, 4096])
    ap.add_argument("--mlups-core", type=float, default=60.0, help="measured MLUPS of one rank alone")
    ap.add_argument("--bw-core", type=float, default=40.0, help="copy bandwidth one core gets, GB/s")
    ap.add_argument("--bw-node", type=float, default=200.0, help="copy bandwidth of a whole node, GB/s")
    ap.add_argument("--cores-per-node", type=int, default=32)
    ap.add_argument("--alpha-shm", type=float, default=1.0, help="shared-memory message latency, us")
    ap.add_argument("--beta-shm", type=float, default=10.0, help="shared-memory message bandwidth, GB/s")
    ap.add_argument("--alpha-net", type=float, default=2.0, help="network latency, us")
    ap.add_argument("--beta-net", type=float, default=12.5, help="network bandwidth per node, GB/s (100 Gb/s)")
    ap.add_argument("--check", metavar="CSV", help="compare with a fluid benchmark CSV instead")
    args = ap.parse_args(argv)
    if args.check:
        return check(args)
    project(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
