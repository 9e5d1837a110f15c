"""Loading gains.yaml: exact numbers, defaults, YAML 1.2 semantics, paths, CSVs, error positions.

The bad-input corpus is exercised end to end in ``test_cli.py``; here the loader is called
directly to check what it builds and the finer points of its errors.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from fractions import Fraction

import numpy as np
import pytest

from omnicert.core.trajectory import Circle, Lemniscate, Line, Waypoints
from omnicert.errors import InputError
from omnicert.input.load import MAX_CSV_ROWS, input_schema, load_spec, spec_from_data
from support import DROP, EXAMPLE, make_data, make_spec

F = Fraction

ROBOT = (
    "robot: {mass: 9.58, yaw_inertia: 0.17, wheel_inertia: 0.52, wheel_radius: 0.03812,"
    " wheel_distance: 0.1877}\n"
)
GAINS = "gains: {K1: [200, 200, 200], K2: [200, 200, 100], R: [200, 200, 30]}\n"


def write(tmp_path, text, name="gains.yaml"):
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def load_error(tmp_path, text) -> InputError:
    with pytest.raises(InputError) as info:
        load_spec(write(tmp_path, text))
    return info.value


# ---- the shipped example ---------------------------------------------------------------------


def test_example_loads_exactly(paper_spec):
    s = paper_spec
    assert s.name == "paper-table1"
    # Exact rationals of the decimals (docs/input.md#exact-inputs): 0.03812 = 1906/50000.
    assert s.robot.wheel_radius == F(1906, 50000)
    assert s.robot.mass == F(958, 100)
    assert s.robot.yaw_inertia == F(17, 100)
    assert s.robot.wheel_inertia == F(52, 100)
    assert s.robot.wheel_distance == F(1877, 10000)
    assert s.robot.wheel_angle_deg == 30
    z = F(0)
    assert ((F(200), z, z), (z, F(200), z), (z, z, F(200))) == s.gains.K1
    assert ((F(200), z, z), (z, F(200), z), (z, z, F(100))) == s.gains.K2
    assert ((F(200), z, z), (z, F(200), z), (z, z, F(30))) == s.gains.R
    assert s.gains.diagonal
    assert isinstance(s.trajectory, Circle)
    assert s.trajectory.radius == F(1, 2)
    assert s.trajectory.angular_rate == F(1, 2)
    assert s.trajectory.heading == "tangent"
    assert s.initial_state is not None
    assert s.initial_state.pose == (z, z, F(3, 2))
    assert s.initial_state.velocity == (z, z, z)
    assert s.limits is None
    assert s.requirements.min_decay_rate == 0
    assert s.warnings == ()


def test_example_source_and_document(paper_spec):
    assert paper_spec.source.sha256 == hashlib.sha256(EXAMPLE.read_bytes()).hexdigest()
    doc = json.loads(paper_spec.document)
    # Numbers are kept as their exact decimal text.
    assert doc["robot"]["wheel_radius"] == "0.03812"
    assert doc["robot"]["mass"] == "9.58"
    assert doc["trajectory"]["heading"] == "tangent"
    assert doc["gains"]["K2"][2][2] == "100"


def test_example_initial_error_by_hand(paper_spec):
    # x1(0) = (0, 0, 1.5), x2(0) = 0; x1d(0) = (0.5, 0, π/2), x2d(0) = (0, ρw, w) = (0, 0.25, 0.5).
    e = paper_spec.initial_error()
    np.testing.assert_allclose(e, [-0.5, 0, 1.5 - math.pi / 2, 0, -0.25, -0.5], atol=1e-15)
    # At speed factor k, only x2* scales: e2 = −k·x2d(0).
    e2 = paper_spec.initial_error(2.0)
    np.testing.assert_allclose(e2[3:], [0, -0.5, -1.0], atol=1e-15)
    np.testing.assert_allclose(e2[:3], e[:3], atol=0)
    assert paper_spec.initial_position_error_norm == pytest.approx(
        math.hypot(0.5, 1.5 - math.pi / 2), rel=1e-15
    )


def test_example_initial_error_enclosure_is_rigorous_and_tight(paper_spec):
    exact = [-0.5, 0.0, 1.5 - math.pi / 2, 0.0, -0.25, -0.5]
    boxes = paper_spec.initial_error_enclosure()
    for (lo, hi), x in zip(boxes, exact, strict=True):
        assert lo <= hi
        assert float(lo) <= x + 1e-15 and x - 1e-15 <= float(hi)
        assert hi - lo < F(1, 10**20)
    # The heading error encloses the true 1.5 − π/2.  π to 50 digits brackets it within 5e-51,
    # far below the float's gap (π − float(π) ≈ 1.2e-16): with no slack, the enclosure must meet
    # the bracket, and must exclude the value built on float(π) (6e-17 away, width < 1e-20).
    pi_lo = F(314159265358979323846264338327950288419716939937510, 10**50)
    pi_hi = pi_lo + F(1, 10**50)
    lo, hi = boxes[2]
    assert lo < F(3, 2) - pi_lo / 2
    assert hi > F(3, 2) - pi_hi / 2
    assert not lo <= F(3, 2) - F(math.pi) / 2 <= hi


def test_no_initial_state():
    s = make_spec(initial_state=DROP)
    assert s.initial_state is None
    assert s.initial_error() is None
    assert s.initial_error_enclosure() is None
    assert s.initial_position_error_norm == 0.0


# ---- defaults and shapes -----------------------------------------------------------------------


def test_defaults(tmp_path):
    spec = load_spec(
        write(
            tmp_path,
            ROBOT + GAINS + "trajectory: {type: circle, radius: 1, angular_rate: 2}\n",
            "my-case.yaml",
        )
    )
    assert spec.name == "my-case"  # the file's stem
    assert spec.robot.wheel_angle_deg == 30
    traj = spec.trajectory
    assert isinstance(traj, Circle)
    assert traj.center == (0, 0)
    assert traj.phase == 0
    assert traj.heading == "tangent"
    assert spec.requirements.min_decay_rate == 0
    assert spec.initial_state is None
    assert spec.limits is None


def test_every_trajectory_type_loads(tmp_path):
    lem = load_spec(
        write(
            tmp_path,
            ROBOT
            + GAINS
            + "trajectory: {type: lemniscate, size: 0.4, angular_rate: -0.3, center: [1, 2]}\n",
        )
    )
    assert isinstance(lem.trajectory, Lemniscate)
    assert lem.trajectory.size == F(2, 5)
    assert lem.trajectory.angular_rate == F(-3, 10)
    assert lem.trajectory.center == (1, 2)
    line = load_spec(
        write(
            tmp_path,
            ROBOT
            + GAINS
            + "trajectory: {type: line, start: [0, 1], velocity: [0.1, 0], heading: 0.5}\n",
        )
    )
    assert isinstance(line.trajectory, Line)
    assert line.trajectory.velocity == (F(1, 10), 0)
    assert line.trajectory.heading == F(1, 2)


def test_full_symmetric_gains_and_zero_K1():
    full = [[F(200), F(10), F(0)], [F(10), F(200), F(0)], [F(0), F(0), F(100)]]
    s = make_spec(gains={"K1": [F(0)] * 3, "K2": full})
    assert tuple(tuple(r) for r in full) == s.gains.K2
    assert not s.gains.diagonal
    assert s.gains.K1 == ((0, 0, 0), (0, 0, 0), (0, 0, 0))  # K1 = 0: Proposition 6


def test_limits_and_requirements():
    s = make_spec(limits={"wheel_torque": F(20)}, requirements={"min_decay_rate": F("0.5")})
    assert s.limits is not None and s.limits.wheel_torque == 20
    assert s.requirements.min_decay_rate == F(1, 2)


def test_angles_that_look_like_degrees_warn():
    s = make_spec(
        trajectory={"type": "circle", "radius": F(1), "angular_rate": F(1), "heading": F(90)}
    )
    assert len(s.warnings) == 1
    assert s.warnings[0].field == "trajectory.heading"
    assert s.warnings[0].suggestion == "1.5708 rad"  # 90 rad read as degrees would be π/2
    assert "1.5708" in str(s.warnings[0])
    s = make_spec(initial_state={"pose": [F(0), F(0), F(-7)], "velocity": [F(0)] * 3})
    assert any(w.field == "initial_state.pose[2]" for w in s.warnings)
    assert make_spec().warnings == ()


# ---- YAML 1.2 semantics --------------------------------------------------------------------------


def test_yaml_12_numbers(tmp_path):
    # YAML 1.2: 2e2 is a number (PyYAML reads it as text), 0x10 is 16.
    text = (
        ROBOT.replace("mass: 9.58", "mass: 2e2").replace("yaw_inertia: 0.17", "yaw_inertia: 0x10")
        + GAINS
    )
    s = load_spec(
        write(tmp_path, text + "trajectory: {type: circle, radius: .5, angular_rate: +1.0e-1}\n")
    )
    assert s.robot.mass == 200
    assert s.robot.yaw_inertia == 16
    assert s.trajectory.radius == F(1, 2)
    assert s.trajectory.angular_rate == F(1, 10)


@pytest.mark.parametrize("value", ["yes", "'true'", "1", "on"])
def test_yaml_12_yes_is_not_a_boolean(tmp_path, value):
    # YAML 1.2 booleans are true and false only; text or numbers are not coerced.
    (tmp_path / "p.csv").write_text("t,x,y,phi\n0,0,0,0\n1,1,0,0\n2,0,0,0\n")
    text = ROBOT + GAINS + f"trajectory: {{type: waypoints, file: p.csv, periodic: {value}}}\n"
    err = load_error(tmp_path, text)
    assert err.field == "trajectory.periodic"
    assert "must be true or false" in err.message


def test_small_aliases_are_fine(tmp_path):
    text = ROBOT + "gains: {K1: [200, 200, 200], K2: &k [200, 200, 100], R: *k}\n"
    s = load_spec(
        write(tmp_path, text + "trajectory: {type: circle, radius: 1, angular_rate: 1}\n")
    )
    assert s.gains.R == s.gains.K2


def test_merge_keys_are_rejected(tmp_path):
    err = load_error(tmp_path, "base: &b {mass: 1}\nrobot:\n  <<: *b\n")
    assert err.line == 3


def test_errors_name_position_and_field(tmp_path):
    robot = ROBOT.replace("wheel_radius: 0.03812", "wheel_radius: -1")
    err = load_error(
        tmp_path, robot + GAINS + "trajectory: {type: circle, radius: 1, angular_rate: 1}\n"
    )
    assert err.field == "robot.wheel_radius"
    assert err.line == 1
    assert err.column == robot.index("-1") + 1
    expected = (
        f"{tmp_path / 'gains.yaml'}:1:{err.column}: robot.wheel_radius: must be > 0, got -1 "
        "(allowed: a number > 0)"
    )
    assert err.one_line() == expected
    assert (err.message, err.allowed) == ("must be > 0, got -1", "allowed: a number > 0")


def test_every_problem_is_reported(tmp_path):
    err = load_error(
        tmp_path,
        "robot: {mass: -1}\n" + GAINS + "trajectory: {type: circle, radius: 1, angular_rate: 1}\n",
    )
    # mass ≤ 0 and the four missing robot fields: five problems, each one line.
    fields = [p.field for p in err.problems]
    assert "robot.mass" in fields and len(fields) == 5
    assert {"robot.yaw_inertia", "robot.wheel_inertia", "robot.wheel_radius"} <= set(fields)
    assert all("\n" not in p.one_line() for p in err.problems)


def test_unknown_key_wins_over_the_missing_key_it_causes(tmp_path):
    err = load_error(
        tmp_path,
        ROBOT.replace("wheel_distance", "wheel_distanse")
        + GAINS
        + "trajectory: {type: circle, radius: 1, angular_rate: 1}\n",
    )
    assert err.field == "robot.wheel_distanse"
    assert "did you mean 'wheel_distance'?" in err.message


def test_a_misspelt_required_key_is_one_problem(tmp_path):
    # k2 is K2 in lower case: the unknown key, with its suggestion, stands for the missing K2.
    err = load_error(
        tmp_path,
        ROBOT
        + GAINS.replace("K2:", "k2:")
        + "trajectory: {type: circle, radius: 1, angular_rate: 1}\n",
    )
    assert [p.field for p in err.problems] == ["gains.k2"]
    assert err.message == "unknown key 'k2' in gains; did you mean 'K2'?"
    assert err.allowed == "allowed: K1, K2, R"
    assert err.suggestion == "K2"


def test_a_misspelt_key_and_another_missing_one_are_two_problems(tmp_path):
    robot = ROBOT.replace("wheel_distance", "wheel_distanse").replace("mass: 9.58, ", "")
    err = load_error(
        tmp_path, robot + GAINS + "trajectory: {type: circle, radius: 1, angular_rate: 1}\n"
    )
    assert [p.field for p in err.problems] == ["robot.wheel_distanse", "robot.mass"]
    assert err.problems[1].message == "is required but missing"


@pytest.mark.parametrize(
    ("typed", "meant"),
    [("cirlce", "circle"), ("Circle", "circle"), ("lemniskate", "lemniscate"), ("square", None)],
)
def test_a_misspelt_trajectory_type_is_suggested(tmp_path, typed, meant):
    err = load_error(tmp_path, ROBOT + GAINS + f"trajectory: {{type: {typed}, radius: 1}}\n")
    assert err.field == "trajectory.type" and err.suggestion == meant
    hint = f"; did you mean {meant!r}?" if meant else ""
    assert err.message == f"unknown trajectory type {typed!r}{hint}"
    assert err.allowed == "allowed: circle, lemniscate, line, waypoints"


@pytest.mark.parametrize(
    ("typed", "meant"), [("tangnet", "tangent"), ("Tangent", "tangent"), ("pi", None)]
)
def test_a_misspelt_heading_is_suggested(tmp_path, typed, meant):
    trajectory = f"trajectory: {{type: circle, radius: 1, angular_rate: 1, heading: {typed}}}\n"
    err = load_error(tmp_path, ROBOT + GAINS + trajectory)
    assert err.field == "trajectory.heading" and err.suggestion == meant
    assert err.allowed == "allowed: 'tangent' or a number [rad]"


def test_a_misspelt_section_is_suggested_whatever_its_case(tmp_path):
    err = load_error(
        tmp_path, ROBOT.replace("robot:", "Robot:") + GAINS + "trajectory: {type: line}\n"
    )
    assert err.field == "Robot" and err.suggestion == "robot"
    assert "robot" not in [p.field for p in err.problems]  # not also "robot is missing"


def test_unknown_trajectory_key_suggests_from_its_type(tmp_path):
    err = load_error(
        tmp_path, ROBOT + GAINS + "trajectory: {type: lemniscate, sise: 1, angular_rate: 1}\n"
    )
    assert err.field == "trajectory.sise"
    assert "did you mean 'size'?" in err.message


def test_spec_from_data_without_positions():
    data = make_data(robot={"mass": F(-1)})
    with pytest.raises(InputError) as info:
        spec_from_data(data)
    assert info.value.one_line().startswith("<data>: robot.mass: must be > 0")
    assert info.value.line is None


def test_spec_from_data_rejects_non_mappings():
    with pytest.raises(InputError, match="must be a mapping"):
        spec_from_data([1, 2, 3])


@pytest.mark.parametrize(
    "value,message",
    [
        (F(10) ** 10, "too large"),
        (F(-(10**10)), "too large"),
        (float("nan"), "finite"),
        (float("inf"), "finite"),
        ("9.58", "got the text '9.58'"),
        (True, "got true"),
        (None, "got null"),
        ([1], "must be a number"),
    ],
)
def test_numbers_must_be_finite_plain_and_in_range(value, message):
    with pytest.raises(InputError) as info:
        spec_from_data(make_data(robot={"mass": value}))
    assert info.value.field == "robot.mass"
    assert message in info.value.message


_NUMBER = "a number, e.g. 9.58, -0.5 or 1e-3"
_GAIN = "a list of 3 numbers (diagonal) or a symmetric 3x3 list of lists"
_LINE = {"type": "line", "start": [F(0), F(0)], "velocity": [F(1), F(0)], "heading": "tangent"}
_CIRCLE_NAN = {"type": "circle", "radius": F(1), "angular_rate": F(1), "heading": math.nan}
_WAYPOINTS_YES = {"type": "waypoints", "file": "p.csv", "periodic": "yes"}


@pytest.mark.parametrize(
    ("changes", "field", "allowed"),
    [
        ({"robot": {"mass": F("-9.58")}}, "robot.mass", "a number > 0"),
        ({"robot": {"mass": "heavy"}}, "robot.mass", _NUMBER),
        ({"robot": {"mass": math.inf}}, "robot.mass", "a finite number"),
        ({"robot": {"mass": F(10) ** 10}}, "robot.mass", "|x| ≤ 1e+09 in SI units"),
        ({"robot": {"wheel_radius": F(1, 10**10)}}, "robot.wheel_radius", "≥ 1e-09 in SI units"),
        ({"requirements": {"min_decay_rate": -1}}, "requirements.min_decay_rate", "a number ≥ 0"),
        ({"initial_state": {"pose": [F(0)]}}, "initial_state.pose", "[number, number, number]"),
        ({"gains": {"K1": [F(1), F(2)]}}, "gains.K1", _GAIN),
        ({"gains": {"R": [F(200), F(200), F(0)]}}, "gains.R", "R ≻ 0"),
        ({"gains": "strong"}, "gains", "a mapping of K1, K2, R"),
        ({"name": "x" * 81}, "name", "1 to 80 printable characters"),
        ({"trajectory": _WAYPOINTS_YES}, "trajectory.periodic", "true or false"),
        ({"trajectory": _LINE}, "trajectory.heading", _NUMBER),
        ({"trajectory": _CIRCLE_NAN}, "trajectory.heading", "'tangent', or a finite number"),
    ],
)
def test_every_constraint_message_says_what_is_allowed(changes, field, allowed):
    with pytest.raises(InputError) as info:
        spec_from_data(make_data(**changes))
    err = info.value
    assert err.field == field
    assert err.allowed == f"allowed: {allowed}"
    assert err.to_dict()["allowed"] == f"allowed: {allowed}"
    assert err.one_line().endswith(f"{err.message} (allowed: {allowed})")


def test_positive_quantities_have_a_floor():
    with pytest.raises(InputError, match="too small"):
        make_spec(robot={"wheel_radius": F(1, 10**10)})
    assert make_spec(robot={"wheel_radius": F(1, 10**9)}).robot.wheel_radius == F(1, 10**9)


# ---- waypoints CSV -------------------------------------------------------------------------------


def waypoint_yaml(file, periodic=False):
    return (
        ROBOT
        + GAINS
        + f"trajectory: {{type: waypoints, file: {file}, periodic: {str(periodic).lower()}}}\n"
    )


def test_csv_path_is_relative_to_the_yaml_folder(tmp_path, monkeypatch):
    folder = tmp_path / "case"
    (folder / "data").mkdir(parents=True)
    (folder / "data" / "path.csv").write_text("t,x,y,phi\n0,0,0,0\n1,1,0,0\n2,1,1,0.5\n")
    path = write(folder, waypoint_yaml("data/path.csv"))
    monkeypatch.chdir(tmp_path)  # anywhere but the YAML's folder
    spec = load_spec(path)
    assert isinstance(spec.trajectory, Waypoints)
    assert spec.trajectory.times == (0.0, 1.0, 2.0)
    assert spec.trajectory.phis == (0.0, 0.0, 0.5)


def test_csv_with_bom_blank_lines_and_spaces(tmp_path):
    (tmp_path / "p.csv").write_bytes(
        "\ufeffT, X, Y, Phi\n\n0, 0, 0, 0\n 1,1,0,0\n\n2,1,1,0\n".encode()
    )
    spec = load_spec(write(tmp_path, waypoint_yaml("p.csv")))
    assert spec.trajectory.xs == (0.0, 1.0, 1.0)


def test_csv_symlink_leaving_the_folder_is_rejected(tmp_path):
    outside = tmp_path / "outside.csv"
    outside.write_text("t,x,y,phi\n0,0,0,0\n1,1,0,0\n")
    folder = tmp_path / "case"
    folder.mkdir()
    os.symlink(outside, folder / "link.csv")
    err = load_error(folder, waypoint_yaml("link.csv"))
    assert err.field == "trajectory.file"
    assert "leaves the YAML file's folder" in err.message


@pytest.mark.parametrize(
    "content,message,line",
    [
        ("", "is empty", None),
        ("t,x,y,phi\n0,0,0,0\n", "has 1 rows", None),
        ("t,x,y,phi\n0,0,0,0\n1,1,0\n", "has 3 columns", 3),
        ("t,x,y,phi\n0,0,0,0\n1,nan,0,0\n", "is not finite", 3),
        ("t,x,y,phi\n0,0,0,0\n1,1e10,0,0\n", "too large", 3),
        ("t,x,y,phi\n0,0,0,0\n0,1,0,0\n", "does not increase", 3),
        ("x,y,phi,t\n0,0,0,0\n1,1,0,0\n", "(allowed: exactly t,x,y,phi)", 1),
    ],
)
def test_bad_csv_content(tmp_path, content, message, line):
    (tmp_path / "p.csv").write_text(content)
    err = load_error(tmp_path, waypoint_yaml("p.csv"))
    assert message in err.one_line()
    assert err.line == line
    assert err.file.endswith("p.csv")


def test_csv_not_utf8(tmp_path):
    (tmp_path / "p.csv").write_bytes(b"t,x,y,phi\n0,\xff,0,0\n")
    assert "UTF-8" in load_error(tmp_path, waypoint_yaml("p.csv")).message


def test_csv_row_limit(tmp_path):
    rows = "".join(f"{i},0,0,0\n" for i in range(MAX_CSV_ROWS + 1))
    (tmp_path / "p.csv").write_text("t,x,y,phi\n" + rows)
    err = load_error(tmp_path, waypoint_yaml("p.csv"))
    assert f"more than {MAX_CSV_ROWS} rows" in err.message


def test_periodic_csv_must_close(tmp_path):
    (tmp_path / "p.csv").write_text("t,x,y,phi\n0,0,0,0\n1,1,0,0\n2,0,0,0\n")
    spec = load_spec(write(tmp_path, waypoint_yaml("p.csv", periodic=True)))
    assert spec.trajectory.period == 2.0
    (tmp_path / "q.csv").write_text("t,x,y,phi\n0,0,0,0\n1,1,0,0\n2,0,0.1,0\n")
    err = load_error(tmp_path, waypoint_yaml("q.csv", periodic=True))
    assert "does not repeat the first" in err.message
    assert err.line == 4


# ---- schema --------------------------------------------------------------------------------------


def test_input_schema_is_plain_json():
    schema = input_schema()
    assert json.loads(json.dumps(schema)) == schema
    assert schema["title"] == "omnicert gains.yaml"
