"""prp3: planning, kinematics and servo-loop simulation of 3-PRP parallel robots with PI
and fuzzy-PI control.

Quick start::

    import prp3
    path = prp3.paper.gate_path()          # the paper's pick-and-place motion
    traj = path.sample(n=601)              # t (s), position/velocity/acceleration (mm, s)

Units are mm, s and degrees unless a name says otherwise. Errors are classes of
:mod:`prp3.errors`; those about bad input subclass ``ValueError``.
"""

from __future__ import annotations

from . import errors, fuzzy, paper, servo, sweep, tune
from ._core import __version__
from .errors import (
    DivergenceError,
    InvalidParameterError,
    ParseError,
    Prp3Error,
    UnreachablePoseError,
    UnstableLoopError,
)
from .kinematics import (
    ForwardSolutions,
    JointTrajectory,
    PlanarPRP3,
    Robot,
    SingularityMeasures,
    SpatialPRP3,
    WorkspaceSlice,
)
from .planner import GatePath, PointToPoint, ProfileSample, Quintic, Septic, Trajectory
from .servo import Cascade, ServoResponse

__all__ = [
    "Cascade",
    "ServoResponse",
    "servo",
    "sweep",
    "DivergenceError",
    "ForwardSolutions",
    "GatePath",
    "InvalidParameterError",
    "JointTrajectory",
    "ParseError",
    "PlanarPRP3",
    "PointToPoint",
    "ProfileSample",
    "Prp3Error",
    "Quintic",
    "Robot",
    "Septic",
    "SingularityMeasures",
    "SpatialPRP3",
    "Trajectory",
    "UnreachablePoseError",
    "UnstableLoopError",
    "WorkspaceSlice",
    "__version__",
    "errors",
    "fuzzy",
    "paper",
    "sweep",
    "tune",
]
