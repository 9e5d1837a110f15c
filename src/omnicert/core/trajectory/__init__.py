"""Reference trajectories x1*(t), x2*(t) = ẋ1*(t), ẋ2*(t): sup norms and rigorous enclosures.

Only the reference velocity x2*(t) enters the tracking-error dynamics of (29)
(docs/verdicts.md#claim), so each reference provides, besides float samples for simulation and
plots:

- the sup norms n* = sup‖x2*‖, ρ* = sup‖(x21*, x22*)‖ and sup|φ̇*| (closed form for the
  analytic shapes, rigorous upper bounds for waypoints);
- rigorous ball-arithmetic enclosures of x2* and ẋ2* over time intervals (``flint.arb``), from
  which verification proves that a polytope contains every reference velocity
  (:meth:`Reference.support_upper`) and that a box holds x2* on a time interval
  (:meth:`Reference.velocity_box`).

Time scaling: running a reference k times faster maps x2* to k·x2*(k t)
(docs/verdicts.md#speed-margin); :meth:`Reference.scaled` returns that reference.
"""

from omnicert.core.trajectory.base import Heading, Reference, ReferenceSample, arb_interval
from omnicert.core.trajectory.bounds import planar_velocity_polygon, rigorous_sup
from omnicert.core.trajectory.circle import Circle
from omnicert.core.trajectory.lemniscate import Lemniscate
from omnicert.core.trajectory.line import Line
from omnicert.core.trajectory.scaled import TimeScaled
from omnicert.core.trajectory.waypoints import Waypoints

__all__ = [
    "Circle",
    "Heading",
    "Lemniscate",
    "Line",
    "Reference",
    "ReferenceSample",
    "TimeScaled",
    "Waypoints",
    "arb_interval",
    "planar_velocity_polygon",
    "rigorous_sup",
]
