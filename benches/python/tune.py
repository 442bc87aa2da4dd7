"""prp3.tune against the issue's speed targets: wall times of whole tunings and the cost of
one evaluation against the `simulate_leg` runs it stands for (same work, same run).

1. One PI evaluation (joints 1 and 3, 10⁻⁴ s grid, in a batch of 100 on one thread)
   against two ``Cascade.simulate_leg`` runs: the overhead of costing (target ≤ 1.1×).
2. A 2 000-evaluation nominal PI tuning of both loops (target < 60 s on 2 cores).
3. A 300-evaluation fuzzy-PI tuning of its factors and K_P0, K_I0 (target < 5 min);
   skipped with ``--quick``.
4. A robust PI tuning over 32 plants, 300 evaluations (target < 10 min); skipped with
   ``--quick``.

Usage::

    python benches/python/tune.py [--quick] [--threads K]
"""

from __future__ import annotations

import argparse
import os
import time

import prp3
from _timing import best_of
from prp3.cli.tune import DEFAULT_PARAMS
from prp3.tune.evaluate import Aggregate, Evaluator


def overhead() -> None:
    c = prp3.paper.cascade("pi")
    legs = best_of(lambda: (c.simulate_leg(1), c.simulate_leg(3)), 20)
    ref = prp3.tune.paper_reference((1, 3), 0.3, 1e-4)
    ev = Evaluator("pi", {}, ["speed_kp"], [{}], ref, {"iae": 1.0}, prp3.tune.Constraints(), Aggregate("mean"), 1)
    xs = [(40.0 + 1e-3 * i,) for i in range(100)]
    each = best_of(lambda: ev.costs(xs), 3) / len(xs)
    print(f"1. one PI evaluation {1e3 * each:.3f} ms, two simulate_leg {1e3 * legs:.3f} ms: {each / legs:.2f}x")


def timed(label: str, **kwargs: object) -> None:
    t0 = time.perf_counter()
    r = prp3.tune.optimise(progress=False, **kwargs)  # type: ignore[arg-type]
    print(f"{label}: {time.perf_counter() - t0:.1f} s, {r.evaluations} evaluations, IAE {r.cost:.6g} deg·s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    overhead()
    timed(
        "2. PI, 2000 evaluations", controller="pi", parameters=DEFAULT_PARAMS["pi"], budget=2000, threads=args.threads
    )
    if args.quick:
        return
    fz = DEFAULT_PARAMS["fuzzy-pi"]
    timed("3. fuzzy PI, 300 evaluations", controller="fuzzy-pi", parameters=fz, budget=300, threads=args.threads)
    pi = DEFAULT_PARAMS["pi"]
    timed(
        "4. PI, 32 plants, 300 evaluations",
        controller="pi",
        parameters=pi,
        samples=32,
        budget=300,
        threads=args.threads,
    )


if __name__ == "__main__":
    main()
