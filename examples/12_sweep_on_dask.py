"""12 — The same sweep on a Dask cluster gives the same bits, and a checkpoint lets an
interrupted sweep resume.

Starts a small local cluster (2 worker processes); on a real cluster pass the scheduler's
address to ``prp3.sweep.dask_executor`` (or ``prp3 sweep --scheduler ADDRESS``).
Needs the extra ``prp3[dask]``.
"""

import os
from pathlib import Path

import numpy as np

from prp3 import sweep

try:
    from distributed import Client, LocalCluster
except ImportError:
    raise SystemExit("this example needs dask: pip install 'prp3[dask]'") from None

study = sweep.Study("servo", ("pi",), options={"joints": "3"})
spreads = [sweep.parse_spread("plant.b1=20%"), sweep.parse_spread("gain.speed_kp=10%")]
out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))

if __name__ == "__main__":
    local = sweep.run(study, spreads, samples=16, seed=7)
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            remote = sweep.run(
                study,
                spreads,
                samples=16,
                seed=7,
                executor=client.get_executor(),
                chunk_size=4,
                checkpoint=out / "checkpoint",
            )
    same = local.metrics.tobytes() == remote.metrics.tobytes()
    print(f"Dask and local runs bit-identical: {same}")
    assert same and np.array_equal(local.samples, remote.samples)
    # Rerunning with the same checkpoint does no work: every sample is already there.
    again = sweep.run(
        study, spreads, samples=16, seed=7, checkpoint=out / "checkpoint", progress=lambda done, total: None
    )
    assert again.metrics.tobytes() == local.metrics.tobytes()
    print(again.summary(baseline="pi", contender="pi").per_controller["pi"]["j3.lag_s"])
