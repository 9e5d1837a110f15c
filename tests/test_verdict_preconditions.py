"""A certificate covers the error dynamics while the reference velocity is continuous."""

from __future__ import annotations

from pathlib import Path

from omnicert.input.load import spec_from_data
from omnicert.pipeline import check
from support import make_data


def _waypoints(tmp_path: Path, rows: list[str], periodic: bool = False) -> object:
    (tmp_path / "wp.csv").write_text("t,x,y,phi\n" + "\n".join(rows) + "\n")
    data = make_data(
        trajectory={"type": "waypoints", "file": "wp.csv", "periodic": periodic},
        initial_state=None,
    )
    data.pop("initial_state")
    return spec_from_data(data, file=str(tmp_path / "gains.yaml"), base_dir=tmp_path)


def test_a_velocity_jump_at_the_last_waypoint_is_never_certified(tmp_path: Path) -> None:
    # A straight line at 0.5 m/s that stops dead at t = 4 s: x2* jumps by 0.5 m/s there.
    rows = [f"{t},{0.5 * t},0,0" for t in range(5)]
    result = check(_waypoints(tmp_path, rows), ["closed_form", "lmi"])
    assert result.analysis("lmi").status.value == "certified"  # type: ignore[union-attr]
    assert result.verdict.exit_code == 3
    assert "jumps by 0.5" in result.verdict.reasons[0]


def test_waypoints_that_end_at_rest_can_be_certified(tmp_path: Path) -> None:
    # x = t² (3 − t)/4 on [0, 2]: a cubic with zero velocity at both ends (the not-a-knot spline
    # through its samples is the cubic itself).
    rows = [f"{t / 4},{(t / 4) ** 2 * (3 - t / 4) / 4},0,0" for t in range(9)]
    result = check(_waypoints(tmp_path, rows), ["closed_form", "lmi"])
    assert result.verdict.exit_code == 0, result.verdict.reasons
