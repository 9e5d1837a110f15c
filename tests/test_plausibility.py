"""Plausibility warnings (docs/input.md#plausibility) and ``--strict``.

Each slip is made in a copy of the paper's Table 1 file (certificates/paper-table1/gains.yaml),
so the warning's line and column are those of the slipped value.  Only closed forms are run.
"""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnicert.cli import main
from omnicert.errors import InputError, InputWarning
from omnicert.input.load import load_spec, spec_from_data
from omnicert.input.plausibility import LENGTHS, WHEEL_INERTIA, YAW_INERTIA
from omnicert.sweeps import plan_sweep
from support import EXAMPLE, PAPER_DATA, ROOT

F = Fraction
COMMITTED = sorted(
    [*ROOT.glob("certificates/*/gains.yaml"), *ROOT.glob("tests/analyses/periodic_cases/*.yaml")]
)


def slipped(tmp_path: Path, old: str, new: str, source: Path = EXAMPLE) -> Path:
    """A copy of ``source`` with ``old`` replaced by ``new`` once."""
    text = source.read_text(encoding="utf-8")
    assert old in text, old
    path = tmp_path / "gains.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def only_warning(path: Path) -> InputWarning:
    warnings = load_spec(path).warnings
    assert len(warnings) == 1, [w.one_line() for w in warnings]
    return warnings[0]


# ---- each slip, with its field and place -----------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "field", "where", "suggestion"),
    [
        # 1. lengths: millimetres (or centimetres) typed as metres
        ("radius: 0.03812", "radius: 38.12", "robot.wheel_radius", (9, 17), "0.03812 m"),
        ("radius: 0.03812", "radius: 3.812", "robot.wheel_radius", (9, 17), "0.03812 m"),
        ("wheel_distance: 0.1877", "wheel_distance: 187.7", "robot.wheel_distance", (10, 19),
         "0.1877 m"),
        ("radius: 0.5", "radius: 500", "trajectory.radius", (18, 11), "0.5 m"),
        # 2. degrees typed into a radian field
        ("heading: tangent", "heading: 90", "trajectory.heading", (21, 12), "1.5708 rad"),
        ("pose: [0, 0, 1.5]", "pose: [0, 0, 90]", "initial_state.pose[2]", (23, 16), "1.5708 rad"),
        # 3. an inertia inconsistent with mass x size^2 (or in another unit)
        ("yaw_inertia: 0.17 ", "yaw_inertia: 17 ", "robot.yaw_inertia", (7, 16), None),
        ("yaw_inertia: 0.17 ", "yaw_inertia: 1700 ", "robot.yaw_inertia", (7, 16), "0.17 kg m²"),
        ("yaw_inertia: 0.17 ", "yaw_inertia: 0.0017 ", "robot.yaw_inertia", (7, 16), None),
        ("wheel_inertia: 0.52 ", "wheel_inertia: 520000 ", "robot.wheel_inertia", (8, 18),
         "0.52 kg m²"),
        # 4. gains orders of magnitude from the robot's scale
        ("K1: [200, 200, 200]", "K1: [200000000, 200, 200]", "gains.K1[0]", (13, 8), None),
        ("R:  [200, 200, 30]", "R:  [200, 200, 30000000]", "gains.R[2]", (15, 18), None),
        ("K2: [200, 200, 100]", "K2: [200, 200, 0.0000001]", "gains.K2", (14, 7), None),
    ],
)  # fmt: skip
def test_each_slip_warns_at_its_field(tmp_path, old, new, field, where, suggestion):
    w = only_warning(slipped(tmp_path, old, new))
    assert (w.field, (w.line, w.column), w.suggestion) == (field, where, suggestion)
    assert w.file == str(tmp_path / "gains.yaml")
    line = w.one_line()
    assert line.startswith(f"{w.file}:{where[0]}:{where[1]}: {field}: ")
    assert "\n" not in line and "(plausible: " in line
    if suggestion is not None:
        assert f"did you mean {suggestion}" in line


def test_the_brief_examples_read_as_documented(tmp_path):
    w = only_warning(slipped(tmp_path, "wheel_radius: 0.03812", "wheel_radius: 38.12"))
    assert w.one_line().endswith(
        "gains.yaml:9:17: robot.wheel_radius: 38.12 m is outside the plausible range for a "
        "wheel radius; did you mean 0.03812 m (millimetres typed as metres)? "
        "(plausible: 0.005–0.5 m)"
    )
    assert w.allowed == "plausible: 0.005–0.5 m"


def test_a_whole_gain_too_small_names_every_channel(tmp_path):
    path = slipped(tmp_path, "K2: [200, 200, 100]", "K2: [2e-7, 2e-7, 1e-7]")
    path.write_text(path.read_text().replace("R:  [200, 200, 30]", "R:  [2e-7, 2e-7, 3e-8]"))
    warnings = load_spec(path).warnings
    assert [w.field for w in warnings] == ["gains.K2[0]", "gains.K2[1]", "gains.K2[2]"]
    assert all("damping ratio" in w.message for w in warnings)


def test_a_full_gain_names_its_diagonal_entry(tmp_path):
    source = ROOT / "certificates" / "coupled-circle" / "gains.yaml"
    path = slipped(tmp_path, "[[236.74, 0.0, -4.794]", "[[236740000, 0.0, -4.794]", source)
    w = only_warning(path)
    assert w.field == "gains.K1[0][0]"
    assert (w.line, w.column) == (13, 9)


def test_natural_frequency_of_a_light_robot():
    data = {
        **PAPER_DATA,
        "robot": {
            "mass": F("0.5"),
            "yaw_inertia": F("0.0006"),
            "wheel_inertia": F("0.00001"),
            "wheel_radius": F("0.02"),
            "wheel_distance": F("0.05"),
        },
        "gains": {**PAPER_DATA["gains"], "K1": [F(10**8), F(200), F(200)]},
    }
    (w,) = spec_from_data(data).warnings
    assert w.field == "gains.K1[0]" and "natural frequency" in w.message
    assert w.line is None and w.one_line().startswith("<data>: gains.K1[0]: 100000000 gives")


def test_a_mass_in_grams_shows_in_the_yaw_inertia():
    data = {**PAPER_DATA, "robot": {**PAPER_DATA["robot"], "mass": F(9580)}}
    assert [w.field for w in spec_from_data(data).warnings] == ["robot.yaw_inertia"]


def test_one_warning_per_slip():
    # The wheel distance in millimetres also makes I_p / (M L²) tiny: only the length warns.
    data = {**PAPER_DATA, "robot": {**PAPER_DATA["robot"], "wheel_distance": F("187.7")}}
    assert [w.field for w in spec_from_data(data).warnings] == ["robot.wheel_distance"]


def test_a_warning_and_its_error_are_the_same_line(tmp_path):
    w = only_warning(slipped(tmp_path, "yaw_inertia: 0.17 ", "yaw_inertia: 1700 "))
    e = w.as_error()
    assert isinstance(e, InputError)
    assert e.one_line() == w.one_line() == str(w)
    assert e.suggestion == w.suggestion == "0.17 kg m²"
    assert w.to_dict() == e.to_dict()
    assert w.one_line("warning").startswith(f"{w.file}:7:16: warning: robot.yaw_inertia: ")


# ---- the committed examples ---------------------------------------------------------------------


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: str(p.relative_to(ROOT)))
def test_committed_examples_give_no_warning(path):
    assert load_spec(path).warnings == ()


def test_the_paper_is_inside_the_inertia_bands():
    r = PAPER_DATA["robot"]
    assert YAW_INERTIA.holds(float(r["yaw_inertia"] / (r["mass"] * r["wheel_distance"] ** 2)))
    # I_phi = 0.52 kg m^2 on a 3.8 cm wheel: 37 M r^2 (a gearbox's reflected rotor inertia).
    ratio = float(r["wheel_inertia"] / (r["mass"] * r["wheel_radius"] ** 2))
    assert 30 < ratio < 40 and WHEEL_INERTIA.holds(ratio)


# ---- --strict ---------------------------------------------------------------------------------


def test_strict_makes_warnings_input_errors(tmp_path, capsys):
    path = slipped(tmp_path, "wheel_radius: 0.03812", "wheel_radius: 38.12")
    out = tmp_path / "result.json"
    args = ["check", str(path), "--analyses", "closed_form", "-q"]
    assert main(args) == 0  # a warning alone changes nothing
    captured = capsys.readouterr()
    assert f"{path}:9:17: warning: robot.wheel_radius: 38.12 m" in captured.err
    assert main([*args, "--strict", "--output", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [load_spec(path).warnings[0].one_line()]
    assert not out.exists()  # nothing solved, nothing written


def test_strict_json_is_the_input_error_object(tmp_path, capsys):
    path = slipped(tmp_path, "wheel_radius: 0.03812", "wheel_radius: 38.12")
    path.write_text(path.read_text().replace("heading: tangent", "heading: 90"))
    code = main(["check", str(path), "--analyses", "closed_form", "--strict", "--format", "json"])
    assert code == 2
    document = json.loads(capsys.readouterr().out)
    assert document["error"] == "input_error" and document["exit_code"] == 2
    problems = document["problems"]
    assert [(p["field"], p["line"], p["suggestion"]) for p in problems] == [
        ("robot.wheel_radius", 9, "0.03812 m"),
        ("trajectory.heading", 21, "1.5708 rad"),
    ]
    assert problems[0]["allowed"] == "plausible: 0.005–0.5 m"


def test_strict_passes_the_paper(capsys):
    assert main(["check", str(EXAMPLE), "--analyses", "closed_form", "--strict", "-q"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_strict_with_several_files(tmp_path, capsys):
    path = slipped(tmp_path, "heading: tangent", "heading: 90")
    args = ["check", str(EXAMPLE), str(path), "--analyses", "closed_form", "--format", "json"]
    assert main(args) == 0
    document = json.loads(capsys.readouterr().out)
    # Without --strict the warning is data of the result: a list of one-line strings.
    assert document["results"][1]["warnings"] == [load_spec(path).warnings[0].one_line()]
    assert main([*args, "--strict"]) == 2
    document = json.loads(capsys.readouterr().out)
    assert document["results"][0]["verdict"] == "certified"
    assert document["results"][1]["problems"][0]["field"] == "trajectory.heading"


def test_sweep_strict_refuses_a_point_that_warns(tmp_path, capsys):
    vary = ["robot.wheel_radius=0.03812,38.12"]
    assert plan_sweep(EXAMPLE, vary).size == 2  # without --strict the grid is planned
    with pytest.raises(InputError) as info:
        plan_sweep(EXAMPLE, vary, strict=True)
    assert info.value.field == "robot.wheel_radius" and info.value.line == 9
    assert "at sweep point 1 (robot.wheel_radius=38.12)" in info.value.message
    folder = tmp_path / "out"
    assert main(["sweep", str(EXAMPLE), "--vary", vary[0], "-o", str(folder), "--strict"]) == 2
    assert "did you mean 0.03812 m" in capsys.readouterr().err
    assert not folder.exists()


def test_sweep_strict_refuses_a_file_that_warns(tmp_path):
    path = slipped(tmp_path, "heading: tangent", "heading: 90")
    with pytest.raises(InputError) as info:
        plan_sweep(path, ["robot.mass=9,10:2"], strict=True)
    assert info.value.field == "trajectory.heading" and info.value.line == 21


# ---- properties ---------------------------------------------------------------------------------


def _decimal(lo: int, hi: int, places: int) -> st.SearchStrategy[Fraction]:
    return st.integers(lo, hi).map(lambda n: Fraction(n, 10**places))


@st.composite
def plausible_robots(draw: st.DrawFn) -> dict[str, Fraction]:
    """A robot inside every band: lengths in theirs, inertias consistent with them."""
    radius = draw(_decimal(5, 500, 3))  # 0.005 to 0.5 m
    distance = draw(_decimal(20, 5000, 3))  # 0.02 to 5 m
    mass = draw(_decimal(1, 10_000, 1))  # 0.1 kg to 1 t
    k = draw(_decimal(6, 190, 2))  # I_p / (M L^2)
    rho = draw(st.sampled_from([F(1, 1000), F(1, 100), F(1, 10), F(1), F(37), F(500)]))
    return {
        "mass": mass,
        "yaw_inertia": k * mass * distance**2,
        "wheel_inertia": rho * mass * radius**2,
        "wheel_radius": radius,
        "wheel_distance": distance,
        "wheel_angle_deg": F(30),
    }


FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(plausible_robots())
def test_lengths_scaled_by_1000_always_warn(robot):
    base = spec_from_data({**PAPER_DATA, "robot": robot}, file="g.yaml").warnings
    assert not [w for w in base if w.field.startswith("robot.")]
    scaled = {**robot}
    for key in ("wheel_radius", "wheel_distance"):
        scaled[key] = robot[key] * 1000
    warnings = spec_from_data({**PAPER_DATA, "robot": scaled}, file="g.yaml").warnings
    by_field = {w.field: w for w in warnings}
    for key in ("wheel_radius", "wheel_distance"):
        w = by_field[f"robot.{key}"]
        band = LENGTHS[("robot", key)]
        assert not band.holds(float(scaled[key]))
        # The value meant is suggested: the length as it was before the slip.
        assert Fraction(w.suggestion.removesuffix(" m")) == robot[key]
        assert "millimetres typed as metres" in w.message


_ANY_SIZE = st.integers(-9, 9).map(lambda e: Fraction(10) ** e)


@FAST
@given(
    robot=st.fixed_dictionaries(
        {
            k: _ANY_SIZE
            for k in ("mass", "yaw_inertia", "wheel_inertia", "wheel_radius", "wheel_distance")
        }
    ),
    gains=st.lists(_ANY_SIZE, min_size=9, max_size=9),
    heading=st.integers(-(10**9), 10**9).map(Fraction),
)
def test_any_valid_input_warns_in_one_line_without_failing(robot, gains, heading):
    data = {
        **PAPER_DATA,
        "robot": {**robot, "wheel_angle_deg": F(30)},
        "gains": {"K1": gains[0:3], "K2": gains[3:6], "R": gains[6:9]},
        "trajectory": {**PAPER_DATA["trajectory"], "heading": heading},
    }
    for w in spec_from_data(data, file="g.yaml").warnings:
        line = w.one_line()
        assert line.startswith("g.yaml: ") and "\n" not in line
        assert "nan" not in line and "inf" not in line
