"""Many fuzzy-PI cascades in one call: ``prp3.servo.simulate_many`` against a Python loop
of ``Cascade.simulate``, same work, same run, printed as ratios.

1. Groups of 2, 3, 4 (the 4-lane batch), 5 and 8 (the 8-lane batch)
   cascades, one thread.
2. Sixteen cascades (two 8-lane batches) on 1 and 2 threads.

Each cascade is the paper's fuzzy PI with its own rest gain K_P0, on joint 3's reference
(0.3 s on the metrics' 10⁻⁵ s grid); times include each run's setup.

Usage::

    python benches/python/many.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import prp3
from _timing import best_of


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    robot, path = prp3.paper.robot(), prp3.paper.gate_path()
    jt = robot.joint_trajectory(path.sample(n=30001))
    t, q = jt.t, jt.motor_angle[:, 2]

    def cascades(n: int) -> list[prp3.Cascade]:
        return [prp3.paper.cascade("fuzzy-pi", speed_kp=30.0 + i) for i in range(n)]

    print("fuzzy-PI cascades, 0.3 s each: a loop of Cascade.simulate against simulate_many")
    for n in (2, 3, 4, 5, 8):
        cs = cascades(n)
        loop = best_of(lambda cs=cs: [c.simulate(t, q) for c in cs], args.repeat)
        many = best_of(lambda cs=cs: prp3.servo.simulate_many(cs, t, q, threads=1), args.repeat)
        how = "4-lane batch" if n <= 4 else "8-lane batch"
        print(f"  {n:2d} cascades ({how}, 1 thread)  loop {loop:6.3f} s  many {many:6.3f} s  ({loop / many:.2f}x)")
    cs = cascades(16)
    loop = best_of(lambda: [c.simulate(t, q) for c in cs], args.repeat)
    for threads in (1, 2):
        many = best_of(lambda threads=threads: prp3.servo.simulate_many(cs, t, q, threads=threads), args.repeat)
        print(
            f"  16 cascades, {threads} thread(s)             "
            f"loop {loop:6.3f} s  many {many:6.3f} s  ({loop / many:.2f}x)"
        )
    # The same bits either way.
    assert np.array_equal(prp3.servo.simulate_many(cs[:3], t, q)[2].output, cs[2].simulate(t, q).output)


if __name__ == "__main__":
    main()
