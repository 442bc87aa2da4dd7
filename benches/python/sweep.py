"""Sweep benchmarks: throughput (samples/s), 1 → 2 thread scaling, Dask overhead against
the local run for the same sweep, and a projection of the paper preset's 10⁴-sample
PI-vs-fuzzy-PI sweep. Usage:

    python benches/python/sweep.py [--servo-samples 100] [--dask-samples 1000]

Same work in every comparison (same study, spreads, seed, samples); the results are
checked bit-identical before a time is reported.
"""

from __future__ import annotations

import argparse
import os
import time

from prp3 import sweep


def timed(fn):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def same(a: sweep.SweepResult, b: sweep.SweepResult) -> None:
    assert a.metrics.tobytes() == b.metrics.tobytes() and a.failures == b.failures


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--servo-samples", type=int, default=100)
    ap.add_argument("--gate-samples", type=int, default=20000)
    ap.add_argument("--dask-samples", type=int, default=1000)
    ap.add_argument("--fuzzy-samples", type=int, default=4)
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")

    pi = sweep.Study("servo", ("pi",))
    spreads = [s for s in sweep.default_spreads("servo")]
    n = args.servo_samples
    t1, r1 = timed(lambda: sweep.run(pi, spreads, n, 1, threads=1))
    t2, r2 = timed(lambda: sweep.run(pi, spreads, n, 1, threads=2))
    same(r1, r2)
    print(
        f"servo PI study (joints 1+3, platform error), {n} samples: "
        f"1 thread {n / t1:.1f} samples/s, 2 threads {n / t2:.1f} samples/s, "
        f"scaling {t1 / t2:.2f}x"
    )

    gate = sweep.default_study("gate")
    g = args.gate_samples
    gs = sweep.default_spreads("gate")
    g1, a = timed(lambda: sweep.run(gate, gs, g, 1, threads=1, chunk_size=g))
    g2, b = timed(lambda: sweep.run(gate, gs, g, 1, threads=2, chunk_size=g))
    same(a, b)
    print(
        f"gate study, {g} samples: 1 thread {g / g1:.0f} samples/s, "
        f"2 threads {g / g2:.0f} samples/s, scaling {g1 / g2:.2f}x"
    )

    d = args.dask_samples
    tl, local = timed(lambda: sweep.run(pi, spreads, d, 3, threads=2))
    from distributed import Client, LocalCluster

    with (
        LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None, silence_logs=40) as cluster,
        Client(cluster) as client,
    ):
        client.submit(sum, [1]).result()  # workers up before timing
        td, remote = timed(lambda: sweep.run(pi, spreads, d, 3, executor=client.get_executor()))
    same(local, remote)
    print(
        f"servo PI study, {d} samples: local 2 threads {tl:.2f} s, Dask LocalCluster "
        f"2 workers x 1 thread {td:.2f} s, overhead {100 * (td / tl - 1):+.1f} %"
    )

    fz = sweep.Study("servo", ("fuzzy-pi",))
    k = args.fuzzy_samples
    # The first fuzzy run of a process tabulates the paper's lookup surface (once per
    # process, the servo preset's cache); time it apart from the per-sample cost.
    ts, _ = timed(lambda: sweep.run(fz, [], 1, 99, threads=1))
    tf, rf = timed(lambda: sweep.run(fz, [], k, 0, threads=1))
    print(f"first fuzzy-PI sample of a process (builds the lookup surface): {ts:.1f} s")
    per_fuzzy = tf / k
    per_pi = t1 / n
    per = per_fuzzy + per_pi
    print(
        f"fuzzy-PI run (joints 1+3, nominal, servo paper preset): {per_fuzzy:.2f} s per "
        f"sample on 1 core ({len(rf.failures)} failures)"
    )
    core_h = 1e4 * per / 3600
    print(
        f"projection, 10^4-sample PI + fuzzy-PI paper-preset sweep: {core_h:.1f} core-hours;"
        f" {1e4 * per / 2 / 3600:.1f} h on this 2-core machine, "
        f"{1e4 * per / 64 / 60 * max(1.0, td / tl):.0f} min on 64 Dask worker cores "
        "(measured Dask overhead applied)"
    )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
