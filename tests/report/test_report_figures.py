"""Figures: the projection of Ω against closed forms, SVG hygiene, missing data, determinism."""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pytest
from report_support import COMMITTED

from omnicert.report.figures import FIGURE_KEYS, region_ellipse, region_section, render_figures


def _support(xs: list[float], ys: list[float], u: np.ndarray) -> float:
    return max(u[0] * x + u[1] * y for x, y in zip(xs, ys, strict=True))


def test_projection_of_a_diagonal_ellipsoid_has_the_closed_form_semi_axes():
    # {eᵀ diag(p) e ≤ c} projects on (e_i, e_j) to the axis-aligned ellipse with semi-axes
    # √(c/p_i), √(c/p_j); with every other coordinate zero the section is the same ellipse.
    p = [4.0, 9.0, 1.0, 0.25, 2.0, 16.0]
    c = 2.0
    for i, j in ((0, 1), (2, 5)):
        for draw in (region_ellipse, region_section):
            xs, ys = draw(np.diag(p).tolist(), c, i, j, points=721)
            assert max(xs) == pytest.approx(math.sqrt(c / p[i]), rel=1e-12)
            assert max(ys) == pytest.approx(math.sqrt(c / p[j]), rel=1e-5)
            assert min(xs) == pytest.approx(-math.sqrt(c / p[i]), rel=1e-12)


def _random_pd(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(6, 6))
    return A @ A.T + 0.5 * np.eye(6)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_projection_support_function_is_cauchy_schwarz(seed):
    # The support function of {eᵀPe ≤ c} in a direction u of the (i, j) plane is
    # max uᵀe = √(c·uᵀ(P⁻¹)_ij u) (Cauchy–Schwarz in the P inner product): the drawn shadow
    # must reach exactly that far in every direction.
    P = _random_pd(seed)
    c = 0.7
    Pinv = np.linalg.inv(P)
    xs, ys = region_ellipse(P.tolist(), c, 2, 5, points=3601)
    for angle in np.linspace(0.0, math.pi, 7):
        u = np.array([math.cos(angle), math.sin(angle)])
        expected = math.sqrt(c * u @ Pinv[np.ix_([2, 5], [2, 5])] @ u)
        assert _support(xs, ys, u) == pytest.approx(expected, rel=1e-5)


@pytest.mark.parametrize("seed", [4, 5])
def test_sampled_points_of_the_ellipsoid_fall_inside_the_shadow(seed):
    # Independent check: points on the 6-D boundary e = √c·P^(-1/2)w, ‖w‖ = 1, project inside
    # the shadow (and one of them, the maximiser, touches it), and the section lies inside.
    P = _random_pd(seed)
    c = 1.3
    rng = np.random.default_rng(seed)
    w = rng.normal(size=(6, 4000))
    w /= np.linalg.norm(w, axis=0)
    vals, vecs = np.linalg.eigh(P)
    points = math.sqrt(c) * (vecs @ np.diag(vals**-0.5) @ vecs.T) @ w
    xs, ys = region_ellipse(P.tolist(), c, 0, 1, points=3601)
    sx, sy = region_section(P.tolist(), c, 0, 1, points=721)
    for angle in np.linspace(0.0, 2 * math.pi, 13):
        u = np.array([math.cos(angle), math.sin(angle)])
        shadow = _support(xs, ys, u)
        assert float(np.max(u @ points[:2])) <= shadow * (1 + 1e-6)
        assert _support(sx, sy, u) <= shadow * (1 + 1e-6)


def test_example_figures_are_all_drawn_and_their_ids_are_unique(example_figures):
    assert [f.key for f in example_figures] == list(FIGURE_KEYS)
    assert all(f.svg and not f.missing for f in example_figures)
    assert [f.number for f in example_figures] == list(range(1, len(FIGURE_KEYS) + 1))
    seen: set[str] = set()
    for f in example_figures:
        assert f.svg is not None
        assert f.svg.startswith("<svg") and "<?xml" not in f.svg and "<metadata" not in f.svg
        ids = re.findall(r'\bid="([^"]+)"', f.svg)
        assert all(i.startswith(f"f{f.number}-") for i in ids)
        assert not seen & set(ids)  # one HTML page holds every figure: no id twice
        seen |= set(ids)
        # Every reference points at an id of the same figure.
        refs = re.findall(r'(?:href="#|url\(#)([^")]+)', f.svg)
        assert set(refs) <= set(ids)


def test_figures_carry_no_user_text(hostile_doc):
    # Text is drawn as glyph paths; in any case no figure prints the case name.
    for f in render_figures(hostile_doc):
        if f.svg:
            assert "<text" not in f.svg and "script" not in f.svg


def test_captions_state_the_recorded_numbers(example_doc, example_figures):
    captions = {f.key: f.caption for f in example_figures}
    sim = example_doc["analyses"]["simulation"]
    assert f"{max(sim['peak_wheel_torque']):.4g} N m" in captions["torques"]
    assert "no torque limit declared" in captions["torques"]
    assert "paper Fig. 2" in captions["path"]
    assert "inside Ω" in captions["region"]
    lmi = example_doc["analyses"]["lmi"]
    assert f"{max(lmi['certified_peak_wheel_torque']):.4g} N m" in captions["torques"]


def _without(doc: dict[str, Any], *analyses: str) -> dict[str, Any]:
    out = dict(doc)
    out["analyses"] = {
        k: (
            {"sound": v.get("sound"), "status": "skipped", "reason": "not requested"}
            if k in analyses
            else v
        )
        for k, v in doc["analyses"].items()
    }
    fd = dict(doc["figure_data"])
    if "simulation" in analyses:
        fd["simulation"] = None
    if "lmi" in analyses:
        fd["region"] = None
        fd["speed_curves"] = dict(fd["speed_curves"], lmi_local_decay_rate=None)
    out["figure_data"] = fd
    return out


def test_a_missing_simulation_says_not_run_with_its_reason(example_doc):
    figures = {f.key: f for f in render_figures(_without(example_doc, "simulation"))}
    for key in ("path", "torques", "errors"):
        assert figures[key].svg is None
        assert figures[key].missing == "not run: not requested"
    # The region is still drawn, without the simulated error.
    assert figures["region"].svg is not None
    assert "simulated" not in figures["region"].caption


def test_a_missing_lmi_leaves_the_region_out_and_the_truth_in(example_doc):
    figures = {f.key: f for f in render_figures(_without(example_doc, "lmi"))}
    assert figures["region"].svg is None
    assert figures["region"].missing.startswith("not run: no LMI region to draw")
    assert figures["decay_rate"].svg is not None
    assert figures["speed_margins"].svg is not None


def test_figures_are_deterministic(example_doc, example_figures):
    again = render_figures(example_doc)
    assert [f.svg for f in again] == [f.svg for f in example_figures]


@pytest.mark.slow
def test_drawing_leaves_no_global_matplotlib_state(example_doc):
    # rcParams are restored, and pyplot (with its global figure manager) is never imported.
    import subprocess
    import sys

    code = (
        "import json, sys, matplotlib\n"
        "from omnicert.report import read_result\n"
        "from omnicert.report.figures import render_figures\n"
        # Reading rcParams['backend'] would itself import pyplot: leave that key out.
        "rc = lambda: {k: matplotlib.rcParams[k] for k in matplotlib.rcParams if k != 'backend'}\n"
        "before = rc()\n"
        f"render_figures(read_result({str(COMMITTED)!r}))\n"
        "print('pyplot' if 'matplotlib.pyplot' in sys.modules else 'no-pyplot', rc() == before)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert out.stdout.split() == ["no-pyplot", "True"]


def test_the_torque_panel_keeps_its_scale_when_computed_torque_is_not_run(example_doc):
    # The empty computed-torque panel shares its y axis with the passive law's: marking it
    # empty must not take the tick labels (the scale in N m) off its neighbour.
    from matplotlib.figure import Figure

    from omnicert.pipeline.output import as_output
    from omnicert.report.figures.simulation import draw_torques
    from omnicert.report.figures.style import NARROW, WIDE

    doc = dict(example_doc)
    sim = dict(doc["figure_data"]["simulation"])
    sim["ct_torque"] = None
    doc["figure_data"] = {**doc["figure_data"], "simulation": sim}
    for layout in (WIDE, NARROW):
        fig = Figure(figsize=(layout.width, 4.0))
        draw_torques(as_output(doc), fig, layout)
        fig.canvas.draw()
        passive, empty = fig.axes[:2]
        assert [t.get_text() for t in passive.get_yticklabels() if t.get_text()], layout
        assert not [
            t.get_text() for t in empty.get_yticklabels() if t.get_visible() and t.get_text()
        ]
