"""Monte Carlo sweeps: determinism (threads, chunks, executors), the draws against an
independent ChaCha20 and scipy's quantiles, failures as results, checkpoints, bad input,
CSV round trip, Ctrl-C."""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import prp3
from prp3 import sweep

sys.path.insert(0, str(Path(__file__).resolve().parent))
import chacha_ref  # noqa: E402

GATE = sweep.Study("gate", ("quintic", "septic"))
SPREADS = [
    sweep.parse_spread("path.t2=10%"),
    sweep.normal("path.lift", 0.0, 1.0, "offset"),
    sweep.truncnormal("path.t1", 0.1, 0.01, 0.08, 0.105),
    sweep.lognormal("path.t3", 0.0, 0.05, "factor"),
    sweep.choice("path.lower", [20.0, 25.0, 30.0], [1.0, 2.0, 1.0]),
]


def same_bits(a: sweep.SweepResult, b: sweep.SweepResult) -> None:
    assert np.array_equal(a.samples, b.samples)
    assert a.drawn.tobytes() == b.drawn.tobytes()
    assert a.metrics.tobytes() == b.metrics.tobytes()
    assert a.failures == b.failures


@pytest.fixture(scope="module")
def reference() -> sweep.SweepResult:
    return sweep.run(GATE, SPREADS, samples=600, seed=12345, threads=1, chunk_size=600)


def test_threads_and_chunks_give_the_same_bits(reference: sweep.SweepResult) -> None:
    for threads, chunk in [(2, 600), (2, 1), (1, 7), (3, 64), (None, None)]:
        same_bits(reference, sweep.run(GATE, SPREADS, 600, 12345, threads=threads, chunk_size=chunk))
    assert reference.complete and reference.version == prp3.__version__


def test_draws_match_an_independent_chacha20_and_scipy(reference: sweep.SweepResult) -> None:
    for i in (0, 1, 77, 599):
        w = chacha_ref.words(12345, i, 1 + len(SPREADS))
        u = [chacha_ref.open01(x) for x in w[1:]]
        row = reference.drawn[i]
        assert row[0] == 0.2 * (0.9 + (1.1 - 0.9) * u[0])  # factor on T2 = 0.2 s
        assert row[1] == pytest.approx(25.0 + stats.norm.ppf(u[1]), rel=0, abs=1e-13)
        a, b = (0.08 - 0.1) / 0.01, (0.105 - 0.1) / 0.01
        tn = 0.1 + 0.01 * stats.truncnorm.ppf(u[2], a, b)
        assert row[2] == pytest.approx(tn, rel=1e-12)
        assert row[3] == pytest.approx(0.1 * np.exp(0.05 * stats.norm.ppf(u[3])), rel=1e-14)
        cdf = np.cumsum([1.0, 2.0, 1.0]) / 4.0
        assert row[4] == [20.0, 25.0, 30.0][int(np.searchsorted(cdf, u[4], side="right"))]


def test_normal_quantile_against_scipy_over_the_range() -> None:
    # One sweep parameter drawn absolute N(0, 1): the draws are Φ⁻¹(u) of the stream.
    res = sweep.run(GATE, [sweep.normal("path.start_x", 0.0, 1.0)], 2000, 9, chunk_size=2000)
    u = np.array([chacha_ref.open01(chacha_ref.words(9, i, 2)[1]) for i in range(0, 2000, 10)])
    z = stats.norm.ppf(u)
    got = res.drawn[::10, 0]
    assert np.max(np.abs(got - z) / np.maximum(1.0, np.abs(z))) < 4e-15
    # Moments of 2000 draws: 5 standard errors.
    assert abs(res.drawn[:, 0].mean()) < 5 / np.sqrt(2000)


def test_metrics_are_the_planners_on_the_drawn_values(reference: sweep.SweepResult) -> None:
    for i in (3, 500):
        t1, lift, t3, t2, lower = (reference.drawn[i][k] for k in (2, 1, 3, 0, 4))
        for c, profile in enumerate(("quintic", "septic")):
            path = prp3.GatePath((305, 0, -450), (-305, 0, -450), lift, lower, (t1, t2, t3), (0.05, 0.05), profile)
            v, a = path.peaks(2001)
            m = reference.metrics[i, c]
            assert m[0] == path.duration
            assert (m[1], m[2], m[3], m[4]) == (v[0], v[2], a[0], a[2])


def test_paired_summary(reference: sweep.SweepResult) -> None:
    s = reference.summary()
    assert (s.baseline, s.contender) == ("quintic", "septic")
    d = reference.metric("septic", "peak_ax_mm_s2") - reference.metric("quintic", "peak_ax_mm_s2")
    p = s.paired["peak_ax_mm_s2"]
    assert p.mean == pytest.approx(np.mean(d)) and p.median == pytest.approx(np.median(d))
    assert p.p5 == pytest.approx(np.percentile(d, 5))
    assert p.p95 == pytest.approx(np.percentile(d, 95))
    # The septic's peak acceleration 84/(5√5) = 7.51 exceeds the quintic's 10/√3 = 5.77.
    assert p.win_rate == 0.0 and p.n == 600
    assert s.paired["duration_s"].win_rate == 0.5  # identical durations: all ties
    assert "no failed runs" in str(s)
    json.dumps(s.to_dict())


def test_invalid_draws_are_per_sample_failures() -> None:
    res = sweep.run(GATE, [sweep.normal("path.t2", 0.0, 0.15, "offset")], 300, 4)
    assert res.complete and len(res.samples) == 300
    bad = res.drawn[:, 0] <= 0.05  # T2 must exceed both 0.05 s overlaps
    assert bad.any() and not bad.all()
    assert np.array_equal(res.failed(), bad)
    assert {f.kind for f in res.failures} == {"invalid-parameter"}
    assert all("overlap" in f.message or "duration" in f.message for f in res.failures)
    assert np.isnan(res.metrics[bad]).all() and np.isfinite(res.metrics[~bad]).all()
    assert res.summary().paired["peak_vx_mm_s"].n == int((~bad).sum())


def test_bad_input_is_named() -> None:
    with pytest.raises(prp3.InvalidParameterError, match="path.t2, path.t3") as e:
        sweep.run(GATE, [sweep.uniform("path.t9", 0, 1)], 10)
    assert e.value.parameter == "parameter"
    with pytest.raises(prp3.InvalidParameterError, match="path.lift.sd") as e:
        sweep.run(GATE, [sweep.normal("path.lift", 0, -1)], 10)
    with pytest.raises(ValueError, match="path.lift.high"):
        sweep.run(GATE, [sweep.uniform("path.lift", 2, 1)], 10)
    with pytest.raises(ValueError, match=r"path.lift.spread"):
        sweep.parse_spread("path.lift=-5%")
    with pytest.raises(ValueError, match="spread"):
        sweep.parse_spread("path.lift~normal(0,1)")
    with pytest.raises(ValueError, match="distribution"):
        sweep.Perturbation("path.lift", "cauchy", (0, 1))
    with pytest.raises(prp3.InvalidParameterError, match="samples") as e:
        sweep.run(GATE, [], 0)
    assert e.value.parameter == "samples"
    with pytest.raises(ValueError, match="seed"):
        sweep.run(GATE, [], 10, seed=-1)
    with pytest.raises(ValueError, match="study"):
        sweep.run(sweep.Study("nope", ("pi",)), [], 10)
    with pytest.raises(ValueError, match="controller|profile"):
        sweep.run(sweep.Study("gate", ("cubic",)), [], 10)
    with pytest.raises(ValueError, match="nominal"):
        sweep.Study("gate", ("quintic",), {"path.t7": 1.0}).describe()


def test_csv_reads_back_bit_exact(reference: sweep.SweepResult, tmp_path: Path) -> None:
    res = sweep.run(GATE, [sweep.normal("path.t2", 0.0, 0.15, "offset")], 50, 4)
    path = res.to_csv(tmp_path / "results.csv")
    cols, samples, values = sweep.read_csv(path)
    assert cols[0] == "sample" and cols[1] == "path.t2" and cols[2] == "quintic.duration_s"
    assert np.array_equal(samples, res.samples)
    assert values[:, :1].tobytes() == res.drawn.tobytes()
    np.testing.assert_array_equal(values[:, 1:], res.metrics.reshape(50, -1))  # NaN-aware
    ok = np.isfinite(values[:, 1:])
    assert values[:, 1:][ok].tobytes() == res.metrics.reshape(50, -1)[ok].tobytes()


def test_checkpoint_resume_and_refusal(reference: sweep.SweepResult, tmp_path: Path) -> None:
    ck = tmp_path / "ck"
    calls = []

    def stop_after_first_chunk(done: int, total: int) -> None:
        calls.append(done)
        if done >= 100:
            raise KeyboardInterrupt

    with pytest.raises(sweep.SweepInterrupted) as e:
        sweep.run(GATE, SPREADS, 600, 12345, chunk_size=100, checkpoint=ck, progress=stop_after_first_chunk)
    partial = e.value.result
    assert 100 <= len(partial.samples) < 600 and not partial.complete
    k = len(partial.samples)
    assert partial.drawn.tobytes() == reference.drawn[:k].tobytes()
    assert len(list(ck.glob("chunk-*.json"))) >= 1
    # Resume: only the missing samples run, and the whole equals an uninterrupted run.
    seen = []
    resumed = sweep.run(GATE, SPREADS, 600, 12345, chunk_size=100, checkpoint=ck, progress=lambda d, t: seen.append(d))
    same_bits(reference, resumed)
    assert seen[0] > k  # the first report already counts the checkpointed samples
    # Growing the sweep reuses the first 600 samples.
    more = sweep.run(GATE, SPREADS, 650, 12345, checkpoint=ck)
    assert more.drawn[:600].tobytes() == reference.drawn.tobytes()
    # Another seed, another spread or a corrupt chunk: refused, never mixed.
    with pytest.raises(sweep.CheckpointError, match="seed"):
        sweep.run(GATE, SPREADS, 600, 1, checkpoint=ck)
    with pytest.raises(sweep.CheckpointError, match="perturbations"):
        sweep.run(GATE, SPREADS[:2], 600, 12345, checkpoint=ck)
    # A model that changed inside one version (the fingerprint cannot see it): a chunk
    # written by "another build" (a metric moved by one ulp, checksum valid) is refused.
    chunk = sorted(ck.glob("chunk-*.json"))[0]
    pristine = chunk.read_text()
    doc = json.loads(pristine)
    del doc["sha256"]
    doc["metrics"][1] = float.hex(np.nextafter(float.fromhex(doc["metrics"][1]), np.inf))
    doc["sha256"] = hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()
    chunk.write_text(json.dumps(doc))
    with pytest.raises(sweep.CheckpointError, match=r"sample 0 no longer reproduces .*metrics\[1\]"):
        sweep.run(GATE, SPREADS, 600, 12345, checkpoint=ck)
    chunk.write_text(pristine)
    same_bits(reference, sweep.run(GATE, SPREADS, 600, 12345, checkpoint=ck))
    doc = json.loads(pristine)
    doc["drawn"][0] = float.hex(1.0)
    chunk.write_text(json.dumps(doc))
    with pytest.raises(sweep.CheckpointError, match="corrupt"):
        sweep.run(GATE, SPREADS, 600, 12345, checkpoint=ck)
    chunk.write_text("{ truncated")
    with pytest.raises(sweep.CheckpointError, match="unreadable"):
        sweep.run(GATE, SPREADS, 600, 12345, checkpoint=ck)


def test_process_pool_gives_the_same_bits(reference: sweep.SweepResult) -> None:
    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as ex:
        same_bits(reference, sweep.run(GATE, SPREADS, 600, 12345, executor=ex, chunk_size=50))


def test_results_pickle(reference: sweep.SweepResult) -> None:
    import pickle

    back = pickle.loads(pickle.dumps(reference))
    same_bits(reference, back)
    assert back.study == GATE and back.perturbations == tuple(SPREADS)
    for p in SPREADS:
        assert pickle.loads(pickle.dumps(p)) == p
        assert sweep.Perturbation.from_dict(p.to_dict()) == p


def test_scenario_file(tmp_path: Path) -> None:
    f = tmp_path / "s.toml"
    f.write_text(
        'study = "gate"\ncontrollers = ["quintic"]\nsamples = 20\nseed = 5\n'
        '[nominal]\n"path.lift" = 30.0\n'
        '[spread]\n"path.t2" = "10%"\n"path.lower" = "+=uniform(-1, 1)"\n'
    )
    study, spreads, settings = sweep.load_scenario(f)
    assert study.nominal == {"path.lift": 30.0} and settings == {"samples": 20, "seed": 5}
    assert [str(p) for p in spreads] == ["path.t2*=uniform(0.9, 1.1)", "path.lower+=uniform(-1.0, 1.0)"]
    f.write_text('study = "gate"\nbogus = 1\n')
    with pytest.raises(ValueError, match="bogus"):
        sweep.load_scenario(f)
    # Not text, or too big to be a scenario (read no further than the limit).
    f.write_bytes(b"study = \xff\n")
    with pytest.raises(prp3.ParseError, match="line 1: not UTF-8") as err:
        sweep.load_scenario(f)
    assert err.value.line == 1
    f.write_text('study = "gate"\nseed = [\n')
    with pytest.raises(prp3.ParseError, match="valid TOML") as err:
        sweep.load_scenario(f)
    assert err.value.line == 3
    with f.open("wb") as fh:
        fh.truncate(17 << 20)
    with pytest.raises(prp3.InvalidParameterError, match="16 MiB"):
        sweep.load_scenario(f)


def test_sigint_stops_within_a_second_and_keeps_samples(tmp_path: Path) -> None:
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-m",
        "prp3",
        "sweep",
        "--study",
        "gate",
        "--samples",
        "3000000",
        "--chunk-size",
        "3000000",
        "--threads",
        "1",
        "--out",
        str(out),
        "--quiet",
        "--no-plots",
    ]

    def deliverable() -> None:
        # The child gets SIGINT's default action back, unblocked: an ignored SIGINT is
        # inherited through exec (a shell without job control starts background jobs
        # so, and so may a library in this test process), and Python then installs no
        # KeyboardInterrupt handler, so the sweep would never see the signal.
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})

    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=deliverable)
    # Wait until the sweep is under way (the header is printed before the work starts).
    assert proc.stdout is not None
    proc.stdout.readline()
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    sent = time.monotonic()
    stdout, stderr = proc.communicate(timeout=60)
    elapsed = time.monotonic() - sent
    assert proc.returncode == 130, stderr
    assert "interrupted" in stdout
    # The bound the issue sets, with room for writing the partial results.
    assert elapsed < 30
    cols, samples, values = sweep.read_csv(out / "results.csv")
    assert 0 < len(samples) < 3_000_000
    # The kept rows are exactly what those samples give when run again.
    study, spreads = sweep.default_study("gate"), sweep.default_spreads("gate")
    pick = samples[:: max(1, len(samples) // 500)].tolist()
    s, drawn, metrics, _, _ = prp3._core.sweep_run(study._core_args(), [p._core_args() for p in spreads], 0, pick, 1)
    keep = np.isin(samples, pick)
    assert np.array_equal(s, pick)
    assert values[keep].tobytes() == np.hstack([drawn, metrics]).tobytes()


def test_unreachable_scheduler_fails_fast() -> None:
    pytest.importorskip("distributed")
    start = time.monotonic()
    with pytest.raises(sweep.SchedulerError, match="cannot reach"):
        with sweep.dask_executor("tcp://127.0.0.1:9", timeout=2.0):
            pass
    assert time.monotonic() - start < 20


def _worker_pids(client: object) -> list[int]:
    return sorted(client.run(os.getpid).values())  # type: ignore[attr-defined]


@pytest.fixture(scope="module")
def cluster():  # type: ignore[no-untyped-def]
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=40,
        ) as c,
        distributed.Client(c) as client,
    ):
        yield client


def test_dask_gives_the_same_bits(cluster, reference: sweep.SweepResult) -> None:  # type: ignore[no-untyped-def]
    res = sweep.run(GATE, SPREADS, 600, 12345, executor=cluster.get_executor(), chunk_size=75)
    same_bits(reference, res)


def test_dask_survives_a_killed_worker(cluster) -> None:  # type: ignore[no-untyped-def]
    spreads = SPREADS[:2]
    local = sweep.run(GATE, spreads, 20_000, 2, chunk_size=20_000)
    pids = _worker_pids(cluster)
    killed = []

    def kill_once(done: int, total: int) -> None:
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    res = sweep.run(GATE, spreads, 20_000, 2, executor=cluster.get_executor(), chunk_size=500, progress=kill_once)
    assert killed
    assert res.complete
    same_bits(local, res)
    cluster.wait_for_workers(2, timeout=30)


SERVO_PI = sweep.Study("servo", ("pi",), options={"joints": "3"})
SERVO_SPREADS = [
    sweep.parse_spread("plant.b1=20%"),
    sweep.parse_spread("plant.a2=20%"),
    sweep.parse_spread("geometry.link_length+=normal(0, 0.5)"),
    sweep.parse_spread("path.t2=5%"),
]


def test_servo_sweep_same_bits_locally_and_on_dask(cluster) -> None:  # type: ignore[no-untyped-def]
    a = sweep.run(SERVO_PI, SERVO_SPREADS, 6, 3, threads=1, chunk_size=6)
    assert a.metric_names[0] == "j3.mean_error_deg" and len(a.samples) == 6
    same_bits(a, sweep.run(SERVO_PI, SERVO_SPREADS, 6, 3, threads=2, chunk_size=1))
    same_bits(a, sweep.run(SERVO_PI, SERVO_SPREADS, 6, 3, executor=cluster.get_executor(), chunk_size=2))


def test_servo_registry_names_every_documented_group() -> None:
    names = {p.name for p in sweep.Study("servo", ("pi",)).parameters}
    for n in (
        "plant.b1",
        "plant.a4",
        "plant.gain",
        "load.value",
        "noise.angle_deg",
        "encoder.resolution_deg",
        "geometry.link_length",
        "geometry.rail_radius",
        "geometry.leg1_angle_deg",
        "gain.speed_kp",
        "fuzzy.k_e",
        "fuzzy.k_up",
        "path.t2",
        "path.lift",
        "feedforward.velocity",
        "feedforward.acceleration",
    ):
        assert n in names
    with pytest.raises(ValueError, match="output_scaling"):
        sweep.Study("servo", ("fuzzy-pi",), options={"output_scaling": "cubic"}).describe()
    with pytest.raises(ValueError, match="option"):
        sweep.Study("servo", ("pi",), options={"colour": "red"}).describe()


def test_servo_noise_runs_the_continuous_loop_and_keeps_the_limit_cycle_count() -> None:
    # Measurement noise takes both controllers to the trapezoidal method (the exact one is
    # linear). A faint noise then leaves the fuzzy PI's cycle where the noise-free run has
    # it; the sampled loop at its 1e-8 s counted ≈ 30 % more swings.
    study = sweep.Study("servo", ("pi", "fuzzy-pi"), options={"joints": "3"})
    faint = sweep.run(study, [sweep.Perturbation("noise.angle_deg", "choice", (1e-9,))], 1, 0)
    clean = sweep.run(study, [], 1, 0)
    names = list(faint.metric_names)
    rms, swings = names.index("j3.rms_error_deg"), names.index("j3.kp_swings")
    for c in (0, 1):
        assert abs(faint.metrics[0, c, rms] - clean.metrics[0, c, rms]) < 1e-5
    n_faint, n_clean = faint.metrics[0, 1, swings], clean.metrics[0, 1, swings]
    assert n_clean > 1000 and abs(n_faint - n_clean) < 0.05 * n_clean


def test_servo_actuator_limit_saturates_and_decides_the_limit_cycle() -> None:
    # |u| <= 1 with clamping keeps the fuzzy PI's cycle from starting, |u| <= 3 does not
    # (as the single runs of examples/16 show); the PI, which needs 0.73, is held at 0.5.
    study = sweep.Study("servo", ("pi", "fuzzy-pi"), options={"joints": "3"})
    res = sweep.run(study, [sweep.Perturbation("actuator.limit", "choice", (0.5, 1.0, 3.0))], 6, 1)
    names = list(res.metric_names)
    effort, swings = names.index("j3.peak_effort"), names.index("j3.kp_swings")
    limits = res.drawn[:, list(res.parameters).index("actuator.limit")]
    assert set(limits) == {0.5, 1.0, 3.0}
    for lim, m in zip(limits, res.metrics, strict=True):
        # The PI: held at 0.5, free (≈ 0.73) under the higher limits.
        assert m[0, effort] == 0.5 if lim == 0.5 else 0.7 < m[0, effort] < 0.75
        assert m[1, effort] <= lim
        if lim == 1.0:
            assert m[1, swings] == 0
        if lim == 3.0:
            assert m[1, swings] > 1000 and m[1, effort] == 3.0
    # Off by default: the nominal is no limit.
    nominal = {p.name: p.nominal for p in study.parameters}
    assert nominal["actuator.limit"] == 0.0


def test_servo_feedforward_is_the_cascades_on_the_planners_rates() -> None:
    # The sweep's reference carries the planner's rates (simulate_leg's table), so its
    # feedforward sample is the cascade's own run with that feedforward (to rounding: the
    # Python metrics read the recorded reference, the sweep's the table).
    study = sweep.Study("servo", ("pi",), options={"joints": "3"})
    res = sweep.run(study, [sweep.Perturbation("feedforward.velocity", "choice", (0.0, 1.0))], 6, 3)
    names = list(res.metric_names)
    ff = res.drawn[:, list(res.parameters).index("feedforward.velocity")]
    assert set(ff) == {0.0, 1.0}
    for k in (0.0, 1.0):
        m = prp3.paper.cascade("pi", velocity_feedforward=k).simulate_leg(3, record_step_s=1e-5).metrics()
        rows = res.metrics[ff == k, 0]
        for name in ("mean_error_deg", "rms_error_deg", "lag_s"):
            np.testing.assert_allclose(rows[:, names.index(f"j3.{name}")], m[name], rtol=1e-12, err_msg=name)
    lag = res.metrics[:, 0, names.index("j3.lag_s")]
    assert lag[ff == 1.0].max() < 0.2 * lag[ff == 0.0].min()
    nominal = {p.name: p.nominal for p in study.parameters}
    assert nominal["feedforward.velocity"] == nominal["feedforward.acceleration"] == 0.0


def test_servo_paired_fuzzy_against_pi_on_the_same_sample() -> None:
    study = sweep.Study("servo", ("pi", "fuzzy-pi"), options={"joints": "3"})
    res = sweep.run(study, [], 1, 0)
    pi_only = sweep.run(SERVO_PI, [], 1, 0)
    # Pairing does not change the PI's run.
    assert res.metrics[:, 0].tobytes() == pi_only.metrics[:, 0].tobytes()
    assert not res.failures and np.isfinite(res.metric("fuzzy-pi", "j3.rms_error_deg")).all()
    s = res.summary()
    d = res.metric("fuzzy-pi", "j3.rms_error_deg") - res.metric("pi", "j3.rms_error_deg")
    assert s.paired["j3.rms_error_deg"].mean == d[0] and s.paired["j3.rms_error_deg"].n == 1


def _cli(*args: str, cwd: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Run ``prp3 sweep`` in this process (the fuzzy lookup surface is built once per
    process, so a subprocess would pay for it again)."""
    from prp3.cli import main

    old = os.getcwd()
    os.chdir(cwd)
    try:
        code = main(["sweep", *args])
    finally:
        os.chdir(old)
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_default_study_and_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _cli("--samples", "2", "--quiet", cwd=tmp_path, capsys=capsys)
    assert code == 0, err
    out = tmp_path / "prp3-out" / "sweep"
    for f in ("results.csv", "failures.csv", "summary.json", "distributions.png", "paired.png"):
        assert (out / f).exists(), f
    cols, samples, values = sweep.read_csv(out / "results.csv")
    assert cols[:2] == ["sample", "plant.b1"] and "pi.j3.lag_s" in cols
    api = sweep.run(sweep.default_study(), sweep.default_spreads(), 2, 0)
    assert np.array_equal(samples, api.samples)
    assert values[:, : api.drawn.shape[1]].tobytes() == api.drawn.tobytes()
    flat = api.metrics.reshape(2, -1)
    np.testing.assert_array_equal(values[:, api.drawn.shape[1] :], flat)
    meta = json.loads((out / "summary.json").read_text())
    assert meta["seed"] == 0 and meta["prp3"] == prp3.__version__


def test_cli_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _cli("--study", "gate", "--spread", "path.nope=10%", "--out", "o", cwd=tmp_path, capsys=capsys)
    assert code == 2 and "path.nope" in err and "path.t2" in err
    assert _cli("--study", "gate", "--samples", "0", cwd=tmp_path, capsys=capsys)[0] == 2
    code, _, err = _cli("--study", "gate", "--spread", "path.t2=normal(0.2, -1)", cwd=tmp_path, capsys=capsys)
    assert code == 2 and "path.t2.sd" in err
    start = time.monotonic()
    code, _, err = _cli(
        "--study", "gate", "--samples", "5", "--scheduler", "tcp://127.0.0.1:9", cwd=tmp_path, capsys=capsys
    )
    assert code == 2 and "cannot reach" in err  # a Prp3Error: one line, exit 2
    assert time.monotonic() - start < 30
    code, out, _ = _cli("--list-parameters", cwd=tmp_path, capsys=capsys)
    assert code == 0 and "plant.b1" in out


def test_a_result_without_samples_writes_its_files(tmp_path: Path) -> None:
    # A sweep interrupted before its first chunk: the CLI still writes results.csv.
    import dataclasses

    r = sweep.run(sweep.default_study("gate"), [], 1)
    empty = dataclasses.replace(r, samples=r.samples[:0], drawn=r.drawn[:0], metrics=r.metrics[:0])
    header, samples, values = sweep.read_csv(empty.to_csv(tmp_path / "r.csv"))
    assert header == r.columns() and samples.shape == (0,) and values.shape == (0, len(header) - 1)
    assert "no sample" in str(empty.summary())
