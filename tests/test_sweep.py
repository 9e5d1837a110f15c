"""Design-space sweeps (issue 7): axes, exact grids, vectorised closed forms, agreement with
``check``, interrupt and resume, joblib against Dask, failed points, the report.

Independent references: the Table 1 numbers (docs/paper-errata.md#table-1) for the closed forms;
``pipeline.check`` and the analyses' own functions for the per-point numbers; an uninterrupted
run for the resumed one.
"""

from __future__ import annotations

import json
import math
import os
import random
import signal
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert import sweeps as sweep
from omnicert.analyses import closed_form, linearised
from omnicert.cli import main
from omnicert.errors import InputError
from omnicert.pipeline import check
from omnicert.sweeps import run as sweep_run
from omnicert.sweeps.axes import parse_values
from support import EXAMPLE, ROOT
from support import LINE_YAML as LINE

ENV = {**os.environ, "PYTHONWARNINGS": "error"}
ENV.pop("OMNICERT_DEBUG", None)

#: Three axes, 18 points: certified, not certified (the required rate 0.2745 1/s lies between
#: the LMI's 0.27428 and the true 0.27455 at K2 × 0.5) and refuted (1 1/s is above every true
#: rate) points.
LINE_AXES = [
    "gains.K2*=0.5,1,2",
    "trajectory.velocity[0]=0.1,0.8",
    "requirements.min_decay_rate=0,0.2745,1",
]
TIMING = list(sweep.TIMING_COLUMNS)


@pytest.fixture(scope="module")
def line_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cases") / "line.yaml"
    path.write_text(LINE)
    return path


@pytest.fixture(scope="module")
def line_full(
    line_file: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[sweep.SweepPlan, Path]:
    """The line sweep with --metric full on two workers, with its report."""
    plan = sweep.plan_sweep(line_file, LINE_AXES, "full")
    out = tmp_path_factory.mktemp("line-full")
    sweep.run_sweep(plan, out, executor=sweep.JoblibExecutor(2))
    return plan, out


def _rows(folder: Path) -> list[dict[str, Any]]:
    return sweep.read_table(folder).to_pylist()


def _without_timing(folder: Path) -> Any:
    return sweep.read_table(folder).drop(TIMING).replace_schema_metadata(None)


# ---- axes and exact values ------------------------------------------------------------------


def test_linear_axis_is_exact_rationals() -> None:
    values, log = parse_values("0.1:3:20", "x")
    assert not log and len(values) == 20
    assert values[0] == Fraction("0.1") and values[-1] == 3
    assert all(v == Fraction(1, 10) + i * Fraction(29, 190) for i, v in enumerate(values))
    assert sweep.exact_text(values[1]) == "24/95"  # 0.1 + 2.9/19, not a float
    assert sweep.exact_text(Fraction("0.375")) == "0.375"


def test_log_axis_has_exact_ends_and_short_decimals() -> None:
    values, log = parse_values("0.01:100:5:log", "x")
    assert log and values == tuple(Fraction(t) for t in ("0.01", "0.1", "1", "10", "100"))
    dense, _ = parse_values("1:1.001:50:log", "x")
    assert len(set(dense)) == 50 and dense[0] == 1 and dense[-1] == Fraction("1.001")


def test_list_axis_sorted_exact() -> None:
    values, _ = parse_values("2, 0.5,1e-3", "x")
    assert values == (Fraction(1, 1000), Fraction(1, 2), Fraction(2))


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("gains.K2*", "missing '='"),
        ("gains.K2*=", "no values"),
        ("gains.K2*=1:2", "is not lo:hi:n"),
        ("gains.K2*=1:2:0", "whole number ≥ 1"),
        ("gains.K2*=1:2:x", "whole number ≥ 1"),
        ("gains.K2*=2:1:5", "greater than lo"),
        ("gains.K2*=0:1:5:log", "lo > 0"),
        ("gains.K2*=1:2:3:lin", "is not lo:hi:n"),
        ("gains.K2*=1,1", "repeated"),
        ("gains.K2*=1,abc", "'abc' is not a number"),
        ("gains.K2*=nan", "is not a number"),
        ("gains..K2=1", "bad path segment"),
        ("gains.K3=1", "unknown path 'gains.K3'"),
        ("trajectory.type=1", "is not a number"),
        ("trajectory.heading=1", "is not a number"),  # 'tangent' in the file
        ("gains.K2=1", "is a list"),
        ("gains.K2[5]=1", "unknown path 'gains.K2[5]'"),
        ("gains.K2[0][1]*=2", "applies to a whole gain"),
        ("limits.wheel_torque*=2", "nothing to scale"),
    ],
)
def test_bad_vary_is_one_line_exit_2(
    text: str, says: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code = main(["sweep", str(EXAMPLE), "--vary", text, "-o", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("--vary: ") and says in err, err
    assert not (tmp_path / "out").exists()


def test_unknown_path_lists_the_allowed_paths() -> None:
    with pytest.raises(InputError) as exc:
        sweep.plan_sweep(EXAMPLE, ["gains.K9=1"])
    text = exc.value.one_line()
    for path in (
        "robot.mass",
        "gains.K2[0..2]",
        "gains.K2[i][j]",
        "gains.K2*",
        "trajectory.angular_rate",
        "initial_state.pose[0..2]",
        "requirements.min_decay_rate",
        "limits.wheel_torque",
    ):
        assert path in text


def test_axis_edits_of_the_plain_data() -> None:
    plan = sweep.plan_sweep(
        EXAMPLE, ["gains.K2*=2", "gains.K1[0][1]=5", "gains.R[2]=40", "limits.wheel_torque=20"]
    )
    data = plan.point_data(0)
    assert data["gains"]["K2"] == [400, 400, 200]  # the whole gain scaled, exactly
    assert data["gains"]["K1"] == [[200, 5, 0], [5, 200, 0], [0, 0, 200]]  # both entries, full form
    assert data["gains"]["R"] == [200, 200, 40]
    assert data["limits"] == {"wheel_torque": 20}  # created
    spec = sweep.point_spec(plan, 0)
    assert spec.gains.K1[0][1] == spec.gains.K1[1][0] == 5
    assert plan.data["gains"]["K2"] == [200, 200, 100]  # the file's data is untouched


def test_invalid_point_is_named_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    code = main(
        [
            "sweep",
            str(EXAMPLE),
            "--vary",
            "gains.K2*=-1,1",
            "--vary",
            "trajectory.radius=0.5,1",
            "-o",
            str(out),
            "--quiet",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "gains.K2" in err and "at sweep point 0 (gains.K2*=-1, trajectory.radius=0.5)" in err, (
        err
    )
    assert not out.exists()


def test_overlapping_axes_are_refused() -> None:
    with pytest.raises(InputError, match="two axes vary the same field"):
        sweep.plan_sweep(EXAMPLE, ["gains.K2*=1,2", "gains.K2[0]=1,2"])


# ---- closed forms, vectorised ------------------------------------------------------------


def test_closed_forms_equal_the_scalar_functions_and_the_audit() -> None:
    plan = sweep.plan_sweep(
        EXAMPLE,
        ["gains.K1*=0,0.5,1", "gains.K2[2]=50,100,300", "trajectory.angular_rate=-1,0.2,1,3"],
    )
    cf = plan.closed_forms
    rng = random.Random(7)
    for i in rng.sample(range(plan.size), 12):
        spec = sweep.point_spec(plan, i)
        rec = closed_form.analyse_paper(spec).record
        for key in (
            "eq23_bound",
            "gamma1",
            "gamma2",
            "gamma2_half_restored",
            "gamma3",
            "eq23_speed_margin",
            "gamma3_speed_margin",
            "speed_margin",
        ):
            assert cf[f"paper_{key}"][i] == rec[key], (key, i)  # same operations, same bits
        assert bool(cf["paper_eq23_holds"][i]) == rec["eq23_holds"]
        interval = rec["epsilon_interval"]
        if interval is None:
            assert math.isnan(cf["paper_epsilon_lo"][i]) and math.isnan(cf["paper_epsilon_hi"][i])
        else:
            assert [cf["paper_epsilon_lo"][i], cf["paper_epsilon_hi"][i]] == interval
        g = closed_form.GainEigenvalues.of(spec)
        a = float(spec.robot.a)
        assert cf["corrected_eq23_bound"][i] == closed_form.corrected_speed_bound_eq23(
            g.r_min, g.k2_min, a
        )
        assert bool(cf["pointwise_holds"][i]) == (closed_form.pointwise_margin(spec) > 0)
    # Table 1 (K1 × 1, K2[2] = 100): the bounds of docs/paper-errata.md#table-1, which do not depend
    # on the speed.
    i = (2 * 3 + 1) * 4 + 1
    assert plan.label(i) == "gains.K1*=1, gains.K2[2]=100, trajectory.angular_rate=0.2"
    assert cf["paper_eq23_bound"][i] == pytest.approx(0.242189, abs=1e-6)
    assert cf["corrected_eq23_bound"][i] == pytest.approx(0.484378, abs=1e-6)
    assert cf["pointwise_speed_bound"][i] == pytest.approx(0.849655, abs=1e-6)


def test_pointwise_closed_form_is_tight_at_the_audit_bound(tmp_path: Path) -> None:
    """ρ* < 0.849655 m/s, i.e. w < 1.69931 rad/s on the 0.5 m circle.

    docs/paper-errata.md#table-1.
    """
    plan = sweep.plan_sweep(EXAMPLE, ["trajectory.angular_rate=1.6993,1.6994"])
    assert list(plan.closed_forms["pointwise_holds"]) == [1.0, 0.0]


def _random_inputs(n: int) -> sweep.ClosedFormInputs:
    rng = np.random.default_rng(0)
    diag = np.zeros((n, 3, 3))
    idx = np.arange(3)
    diag[:, idx, idx] = rng.uniform(10, 400, (n, 3))
    return sweep.ClosedFormInputs(
        K1=diag,
        K2=diag * 0.5,
        R=diag * 0.25,
        a=np.full(n, 536.77),
        d_max=np.full(n, 546.35),
        speed_norm=rng.uniform(0, 3, n),
        planar_speed=rng.uniform(0, 2, n),
        e1_norm=np.zeros(n),
        circle_speed=rng.uniform(0, 2, n),
        line_velocity=np.full((n, 2), np.nan),
    )


def test_closed_form_kernel_is_vectorised() -> None:
    """No per-point Python work: the kernel makes exactly as many function calls (Python and C,
    counted by a profile hook) for 10⁵ points as for 10, so a loop over points (calling a scalar
    closed form, eigvalsh or sqrt per point) fails here, on any machine; bench/bench_sweep.py
    measures the speed."""
    calls = 0

    def count(frame: Any, event: str, arg: Any) -> None:
        nonlocal calls
        if event in ("call", "c_call"):
            calls += 1

    sweep.closed_form_columns(_random_inputs(10))  # first call: lazy imports and caches
    counts = []
    for n in (10, 100_000):
        x = _random_inputs(n)
        calls = 0
        previous = sys.getprofile()
        sys.setprofile(count)
        try:
            cf = sweep.closed_form_columns(x)
        finally:
            sys.setprofile(previous)
        counts.append(calls)
        assert all(v.shape == (n,) for v in cf.values())
    assert counts[0] == counts[1] > 0, counts


# ---- the linearised rate ----------------------------------------------------------------


@pytest.mark.parametrize("w", ["0.5", "3", "-2"])
def test_block_triangular_rate_equals_floquet(w: str) -> None:
    plan = sweep.plan_sweep(EXAMPLE, [f"trajectory.angular_rate={w}"])
    spec = sweep.point_spec(plan, 0)
    lr = linearised.linearised_rate(spec.robot, spec.gains, spec.trajectory)
    rate, err, method = lr.decay_rate, lr.error_estimate, lr.method
    assert method == "block_eigenvalues" and err is not None and err < 1e-12
    floquet = linearised.floquet(spec.robot, spec.gains, spec.trajectory).decay_rate
    # The Floquet rate integrates the monodromy at rtol 1e-10 and the block rate is exact: 1e-8
    # (the rtol of check's looser error-estimate run) leaves room for the integration error.
    assert rate == pytest.approx(floquet, rel=1e-8)


def test_coupled_gains_use_floquet() -> None:
    plan = sweep.plan_sweep(EXAMPLE, ["gains.K2[0][2]=10"])
    spec = sweep.point_spec(plan, 0)
    assert linearised.linearised_rate(spec.robot, spec.gains, spec.trajectory).method == "floquet"


# ---- agreement with check -----------------------------------------------------------------


#: Row column → (analysis, key) of check's JSON.
_COMPARED = {
    **{
        f"closed_form_corrected_{k}": ("closed_form_corrected", k)
        for k in ("status", "decay_rate", "speed_margin", "pointwise_margin")
    },
    **{
        f"linearised_{k}": ("linearised", k)
        for k in ("status", "decay_rate", "method", "error_estimate")
    },
    **{
        f"lmi_{k}": ("lmi", k)
        for k in (
            "status",
            "method",
            "decay_rate",
            "local_decay_rate",
            "speed_margin",
            "speed_margin_capped",
            "region_level",
            "e23_bound",
            "solves",
        )
    },
}


@pytest.mark.slow
def test_ten_random_points_equal_check(line_full: tuple[sweep.SweepPlan, Path]) -> None:
    """The column mapping of --metric full: its rows are ``pipeline.check`` of each point (the
    same analyses), so this tests that each row column holds the check JSON key it names (and
    that the point's spec is the one a worker built), on 10 random points; not an independent
    check of the numbers."""
    plan, out = line_full
    rows = {r["point"]: r for r in _rows(out)}
    verdicts = {r["verdict"] for r in rows.values()}
    assert {"certified", "refuted"} <= verdicts
    for i in random.Random(2024).sample(range(plan.size), 10):
        spec = sweep.point_spec(plan, i)
        result = check(spec)
        row = rows[i]
        assert (
            row["verdict"] == result.verdict.kind.value
            and row["exit_code"] == result.verdict.exit_code
        )
        doc = result.to_dict()["analyses"]
        for col, (name, key) in _COMPARED.items():
            column = "solves" if col == "lmi_solves" else col
            assert row[column] == doc[name][key], (i, col)
        paper = doc["closed_form_paper"]
        assert (
            row["paper_gamma3"] == paper["gamma3"]
            and row["paper_speed_margin"] == paper["speed_margin"]
        )


def test_verdict_metric_is_consistent_with_check(
    line_file: Path, line_full: tuple[sweep.SweepPlan, Path], tmp_path: Path
) -> None:
    """The verdict metric gives check's verdict and exit code at every point (issue 10); its
    LMI proof, when the one solve at the requirement suffices, is at the requirement itself."""
    plan = sweep.plan_sweep(line_file, LINE_AXES, "verdict")
    sweep.run_sweep(plan, tmp_path, executor=sweep.JoblibExecutor(1), report=False)
    full = {r["point"]: r for r in _rows(line_full[1])}
    for r in _rows(tmp_path):
        f = full[r["point"]]
        assert (r["verdict"], r["exit_code"]) == (f["verdict"], f["exit_code"])
        if r["lmi_status"] == "certified" and r["lmi_proved_rate"] is not None:
            # The proof claims α rounded down to a multiple of 2⁻⁴⁰ (exact.dyadic_floor): below
            # by at most 9.1e-13, i.e. < 1e-6 relative for α ≥ the rate floor 1e-6.
            # The solve is 2⁻³⁹ above the requirement (or the rate floor) so that the proved
            # rate, rounded down to a multiple of 2⁻⁴⁰ (exact.dyadic_floor), still meets it.
            required = max(r["requirements.min_decay_rate"], 1e-6)
            assert required <= r["lmi_proved_rate"] <= required + 2.0**-39
            assert r["solves"] == 1
        # Both are the exact eigenvalues of the line's constant matrix, by the same function.
        assert r["linearised_decay_rate"] == f["linearised_decay_rate"]


# ---- interrupt and resume -----------------------------------------------------------------

#: 7 × 48 = 336 points: at the verdict plan's speed (issue 16, a few ms a point) a smaller grid
#: can finish between two polls of the journal, before the interrupt lands.
PAPER_AXES = ["gains.K2*=0.5:2:7", "trajectory.angular_rate=0.3:2.5:48"]
PAPER_POINTS = 7 * 48


@pytest.mark.slow  # two CLI sweeps of 336 points; the default run interrupts in process
def test_sigint_then_resume_equals_an_uninterrupted_run(tmp_path: Path) -> None:
    """Must show: a real SIGINT once the journal has rows, then --resume: the final table is
    the uninterrupted one, every point once, and the resumed run computed only the rest."""
    out = tmp_path / "interrupted"
    cmd = [
        sys.executable,
        "-m",
        "omnicert",
        "sweep",
        str(EXAMPLE),
        *[x for a in PAPER_AXES for x in ("--vary", a)],
        "-o",
        str(out),
        "--jobs",
        "2",
    ]
    proc = subprocess.Popen(
        cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT
    )
    journal = out / sweep.FILES["journal"]
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_bytes().count(b"\n") >= 8:
            proc.send_signal(signal.SIGINT)
            break
        time.sleep(0.01)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted after" in err and "--resume" in err and err.count("\n") == 1
    meta = json.loads((out / sweep.FILES["meta"]).read_text())
    assert meta["state"] == "interrupted"
    done = journal.read_bytes().count(b"\n")
    assert 8 <= done < PAPER_POINTS
    with journal.open("ab") as fh:  # a write cut by the interrupt: a partial last line
        fh.write(b'{"point": 335, "gains.K2*": 2.0, "verd')
    resumed = subprocess.run(
        [*cmd, "--resume", "--quiet"],
        env=ENV,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert resumed.returncode == 0, resumed.stderr
    meta = json.loads((out / sweep.FILES["meta"]).read_text())
    assert meta["state"] == "complete"
    assert meta["runs"][-1]["resumed_with"] == done
    assert meta["runs"][-1]["computed"] == PAPER_POINTS - done
    points = [json.loads(line)["point"] for line in journal.read_text().splitlines()]
    assert sorted(points) == list(range(PAPER_POINTS))  # no duplicate, none missing
    reference = tmp_path / "reference"
    plan = sweep.plan_sweep(EXAMPLE, PAPER_AXES)
    sweep.run_sweep(plan, reference, executor=sweep.JoblibExecutor(2), report=False)
    assert _without_timing(out).equals(_without_timing(reference))


def test_interrupt_at_a_given_row_and_resume_in_process(line_file: Path, tmp_path: Path) -> None:
    plan = sweep.plan_sweep(line_file, LINE_AXES)
    seen: list[int] = []

    def stop_after_five(done: int, total: int) -> None:
        seen.append(done)
        if done >= 5:
            raise KeyboardInterrupt

    with pytest.raises(sweep.SweepInterrupted) as exc:
        sweep.run_sweep(
            plan, tmp_path, executor=sweep.JoblibExecutor(1), progress=stop_after_five, report=False
        )
    assert exc.value.done >= 5 and exc.value.total == 18
    lock = tmp_path / sweep.FILES["lock"]
    assert not lock.exists()  # an interrupted run removes its lock file too
    lines = (tmp_path / sweep.FILES["journal"]).read_text().splitlines()
    assert len(lines) == exc.value.done
    with pytest.raises(InputError, match="already holds a sweep"):
        sweep.run_sweep(plan, tmp_path, executor=sweep.JoblibExecutor(1), report=False)
    outcome = sweep.run_sweep(
        plan, tmp_path, executor=sweep.JoblibExecutor(1), resume=True, report=False
    )
    assert outcome.computed == 18 - len(lines) and outcome.exit_code == 1
    assert not lock.exists()
    again = sweep.run_sweep(
        plan, tmp_path, executor=sweep.JoblibExecutor(1), resume=True, report=False
    )
    assert again.computed == 0  # nothing recomputed
    other = sweep.plan_sweep(line_file, ["gains.K2*=0.5,1"])
    with pytest.raises(InputError, match="holds a different sweep"):
        sweep.run_sweep(
            other, tmp_path, executor=sweep.JoblibExecutor(1), resume=True, report=False
        )


def test_the_folder_lock_excludes_a_second_sweep_and_leaves_no_file(
    line_file: Path, tmp_path: Path
) -> None:
    plan = sweep.plan_sweep(line_file, ["gains.K2*=1"])
    lock = tmp_path / sweep.FILES["lock"]
    with sweep_run._folder_lock(tmp_path):
        assert lock.exists()
        with pytest.raises(InputError, match="in use by another running sweep"):
            sweep.run_sweep(plan, tmp_path, executor=sweep.JoblibExecutor(1), report=False)
    assert not lock.exists() and not (tmp_path / sweep.FILES["meta"]).exists()
    lock.write_text("")  # left by a killed run: its lock died with it
    sweep.run_sweep(plan, tmp_path, executor=sweep.JoblibExecutor(1), report=False)
    assert not lock.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        sweep.FILES[k] for k in ("journal", "parquet", "csv", "meta")
    )


# ---- workers and backends -----------------------------------------------------------------


def test_joblib_and_dask_give_the_same_table(line_file: Path, tmp_path: Path) -> None:
    """Must show: joblib (two processes) and a Dask LocalCluster(processes=False): identical
    tables, timing columns aside; and one in-process worker too."""
    from distributed import Client, LocalCluster

    plan = sweep.plan_sweep(line_file, LINE_AXES)
    sweep.run_sweep(plan, tmp_path / "joblib", executor=sweep.JoblibExecutor(2), report=False)
    sweep.run_sweep(plan, tmp_path / "serial", executor=sweep.JoblibExecutor(1), report=False)
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    )
    client = Client(cluster)
    executor = sweep.DaskExecutor(client, owned=(cluster,))
    assert executor.workers == 2
    try:
        sweep.run_sweep(plan, tmp_path / "dask", executor=executor, report=False)
    finally:
        executor.close()
    reference = _without_timing(tmp_path / "joblib")
    assert reference.num_rows == 18
    assert _without_timing(tmp_path / "dask").equals(reference)
    assert _without_timing(tmp_path / "serial").equals(reference)
    meta = json.loads((tmp_path / "dask" / sweep.FILES["meta"]).read_text())
    assert meta["runs"][0]["backend"] == "dask"


def test_a_failing_point_is_a_row(
    line_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from omnicert.analyses.lmi import analysis as lmi_analysis

    real = lmi_analysis._certify_at  # what the analysis and its quick test call

    def flaky(spec: Any, *args: Any, **kwargs: Any) -> Any:
        if spec.gains.K2[0][0] == 200:  # K2 × 1
            raise RuntimeError("solver exploded")
        return real(spec, *args, **kwargs)

    monkeypatch.setattr(lmi_analysis, "_certify_at", flaky)
    plan = sweep.plan_sweep(line_file, LINE_AXES)
    outcome = sweep.run_sweep(plan, tmp_path, executor=sweep.JoblibExecutor(1), report=False)
    rows = _rows(tmp_path)
    bad = [r for r in rows if r["failure"]]
    assert len(rows) == 18 and {r["gains.K2*"] for r in bad} == {1.0}
    assert len(bad) == 4  # the two refuted points of K2 × 1 need no LMI
    assert all(
        r["verdict"] == "internal_error"
        and r["exit_code"] == 4
        and "solver exploded" in r["reason"]
        for r in bad
    )
    assert outcome.exit_code == 4


@pytest.mark.parametrize("metric", ["verdict", "full"])
def test_solver_chatter_never_reaches_a_reason_column(
    monkeypatch: pytest.MonkeyPatch, line_file: Path, tmp_path: Path, metric: str
) -> None:
    from omnicert.numeric import sdp as _sdp

    def failing(*_: object, **__: object) -> None:
        # A solver error whose text carries advice to a terminal user (cvxpy's words).
        raise RuntimeError(
            "Solver 'CLARABEL' failed. Try another solver, or solve with verbose=True for "
            "more information."
        )

    monkeypatch.setattr(_sdp, "_clarabel_solve", failing)
    # At this rate the corrected closed form does not certify either, so the LMI's reason is
    # part of the row's.
    plan = sweep.plan_sweep(line_file, ["requirements.min_decay_rate=0.2745"], metric)
    sweep.run_sweep(plan, tmp_path, executor=sweep.JoblibExecutor(1), report=False)
    (row,) = sweep.read_table(tmp_path).to_pylist()
    assert row["verdict"] == "not_certified"
    assert row["lmi_status"] == "not_certified" and row["failure"] is None
    assert "solver failed: Solver 'CLARABEL' failed" in row["reason"]
    assert "verbose" not in row["reason"] and "Try another solver" not in row["reason"]


def test_exit_codes_of_a_sweep() -> None:
    assert sweep.sweep_exit_code(["certified"] * 3) == 0
    assert sweep.sweep_exit_code(["certified", "refuted", "not_certified"]) == 1
    assert sweep.sweep_exit_code(["certified", "not_certified"]) == 3
    assert sweep.sweep_exit_code(["refuted", "internal_error"]) == 4


# ---- outputs ------------------------------------------------------------------------------


def test_outputs_agree_and_the_report_is_self_contained(
    line_full: tuple[sweep.SweepPlan, Path],
) -> None:
    plan, out = line_full
    table = sweep.read_table(out)
    assert table.column("point").to_pylist() == list(range(18))
    journal = sorted(
        (json.loads(x) for x in (out / sweep.FILES["journal"]).read_text().splitlines()),
        key=lambda r: r["point"],
    )
    assert journal == table.to_pylist()
    import csv

    with (out / sweep.FILES["csv"]).open() as fh:
        csv_rows = list(csv.DictReader(fh))
    assert [
        float(r["certified_decay_rate"]) if r["certified_decay_rate"] else None for r in csv_rows
    ] == table.column("certified_decay_rate").to_pylist()
    meta = json.loads((out / sweep.FILES["meta"]).read_text())
    verdicts = table.column("verdict").to_pylist()
    assert meta["summary"]["counts"] == {
        v: verdicts.count(v) for v in ("certified", "not_certified", "refuted", "internal_error")
    }
    assert verdicts.count("refuted") == 6  # the requirement of 1 1/s is above every true rate
    assert meta["summary"]["exit_code"] == 1 and meta["identity"] == plan.identity()
    html = (out / sweep.FILES["report"]).read_text()
    assert "<script" not in html and "http://" not in html.replace('"http://www.w3.org/', "")
    assert html.count("<svg") == 3 * len(sweep_quantities())  # three pairs of axes, every map
    assert html.count('<details id="section-') == 3 and "line-table1" in html
    import re
    import xml.etree.ElementTree as ET

    for svg in re.findall(r"<svg.*?</svg>", html, flags=re.S):
        ET.fromstring(svg)  # each inline figure is well-formed SVG


def sweep_quantities() -> tuple[Any, ...]:
    from omnicert.report.sweep import QUANTITIES

    return QUANTITIES


def test_report_escapes_user_text_and_marks_verdict_only_maps(tmp_path: Path) -> None:
    from omnicert.report.sweep import render_sweep_html

    meta = {
        "name": "<script>alert(1)</script>",
        "metric": "verdict",
        "input": {"path": "a&b.yaml", "sha256": "0"},
        "axes": [
            {"path": "trajectory.angular_rate", "values": ["0.5", "1"], "values_text": "0.5,1"}
        ],
        "points": 2,
    }
    rows = [
        {
            "point": 0,
            "trajectory.angular_rate_exact": "0.5",
            "verdict": "certified",
            "linearised_decay_rate": 0.2,
        },
        {
            "point": 1,
            "trajectory.angular_rate_exact": "1",
            "verdict": "internal_error",
            "failure": "<b>boom</b>",
            "linearised_decay_rate": 0.1,
        },
    ]
    html = render_sweep_html(meta, rows)
    assert "<script>" not in html and "&lt;script&gt;" in html and "&lt;b&gt;boom" in html
    assert "a&amp;b.yaml" in html and "run the sweep with --metric full" in html
    assert html.count("<svg") == 2  # verdict and linearised rate along the one axis


def test_cli_sweep_writes_every_file(
    line_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "cli"
    code = main(
        [
            "sweep",
            str(line_file),
            "--vary",
            "gains.K2*=0.5,1",
            "-o",
            str(out),
            "--quiet",
            "--jobs",
            "1",
        ]
    )
    text = capsys.readouterr().out
    assert code == 0, text
    assert "2 certified" in text and text.strip().endswith("EXIT 0")
    assert {p.name for p in out.iterdir()} >= {
        "rows.jsonl",
        "rows.parquet",
        "rows.csv",
        "sweep.json",
        "report.html",
    }
    assert (
        main(["sweep", str(line_file), "--vary", "gains.K2*=0.5,1", "-o", str(out), "--quiet"]) == 2
    )
    assert "already holds a sweep" in capsys.readouterr().err
    assert (
        main(["sweep", str(line_file), "--vary", "gains.K2*=1", "-o", str(out), "--jobs", "0"]) == 2
    )
