#!/usr/bin/env python3
"""Fit drift models of the absolute covariances offline (docs/measurements.md, "Covariances").

Input: the file written by the NEES table with FORM_NEES_DUMP=FILE (and FORM_NEES_DRIFT=0,0,0,0,
so that the dumped covariances are without drift). Each row: run, kind (causal/smoothed),
scan, the error (6), its covariance (36) and drift bases with unit rates (36 each), accumulated
along the causal estimates (tests/sim/test_covariance_consistency.cpp, DumpChain). Every model
is linear in its variance rates, so NEES for any rates is P + sum_j q_j B_j without rerunning.

The fit minimizes the mean squared log(NEES mean / dof) of the 6-dof NEES and of its rotation
and position blocks over the runs of seeds other than the held-out one (default s3).
Usage: scripts/fit_drift.py DUMP [--held-out s3]   (needs numpy)
"""
import argparse
import itertools

import numpy as np

BASES = ["rw position m^2/m", "rw rotation rad^2/m", "rw rotation rad^2/rad", "scan position m^2",
         "scan rotation rad^2", "fraction position (m/m)^2", "fraction rotation (rad/m)^2",
         "step-shaped", "rw position m^2/rad", "systematic position (m/scan)^2"]
MODELS = {  # name: (basis indices, log10 grid ranges)
    "random walk per metre": ([0, 1], [(-5, -2), (-10, -5)]),
    "random walk per radian turned": ([8, 2], [(-4, -1), (-6, -2)]),
    "fixed noise per scan": ([3, 4], [(-6, -3), (-9, -5)]),
    "fraction of the distance": ([5, 6], [(-6, -3), (-10, -6)]),
}


def load(path):
    rows = {}
    for line in open(path):
        t = line.split()
        v = np.array(t[3:], float)
        rows.setdefault((t[0], t[1]), []).append((v[:6], v[6:42].reshape(6, 6), v[42:].reshape(-1, 6, 6)))
    return {k: tuple(np.array([r[i] for r in v]) for i in range(3)) for k, v in rows.items()}


def means(data, q, sl):
    out = {}
    for key, (E, P, B) in data.items():
        C = (P + np.einsum("j,rjab->rab", q, B))[:, sl, sl]
        e = E[:, sl]
        out[key] = np.mean(np.sum(e * np.linalg.solve(C, e[:, :, None])[:, :, 0], 1))
    return out


BLOCKS = [(slice(0, 6), 6), (slice(0, 3), 3), (slice(3, 6), 3)]


def cost(data, q, use):
    c = [np.log(m / dof) ** 2 for sl, dof in BLOCKS for k, m in means(data, q, sl).items() if use(k[0])]
    return np.sqrt(np.mean(c))


def report(data, name, q):
    m = means(data, q, slice(0, 6))
    v = np.array(list(m.values()))
    rates = ", ".join(f"{BASES[i]} {q[i]:.3g} (sigma {np.sqrt(q[i]):.3g})" for i in np.nonzero(q)[0])
    print(f"{name}: {rates or 'none'}")
    print(f"  rms log(NEES/6) 6 dof {np.sqrt(np.mean(np.log(v / 6) ** 2)):.2f}, blocks {cost(data, q, lambda n: True):.2f},"
          f" range {v.min():.1f}-{v.max():.1f}")
    for run in sorted({k[0] for k in m}):
        print(f"  {run:34s} causal {m[(run, 'causal')]:7.1f} smoothed {m[(run, 'smoothed')]:7.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dump")
    ap.add_argument("--held-out", default="s3", help="seed suffix left out of the fit")
    a = ap.parse_args()
    data = load(a.dump)
    nb = next(iter(data.values()))[2].shape[1]
    train = lambda run: not run.endswith("/" + a.held_out)
    report(data, "none", np.zeros(nb))
    for name, (idx, ranges) in MODELS.items():
        grids = [np.concatenate([[0], np.logspace(lo, hi, 4 * (hi - lo) + 1)]) for lo, hi in ranges]
        best = None
        for vals in itertools.product(*grids):
            q = np.zeros(nb)
            q[idx] = vals
            c = cost(data, q, train)
            if best is None or c < best[0]:
                best = (c, q)
        report(data, name, best[1])


if __name__ == "__main__":
    main()
