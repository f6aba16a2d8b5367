"""The motion layer: point-to-point planning, constrained motion, time parameterisation."""

from bmmplan.motion.p2p import P2PSettings, plan_p2p, planner_names
from bmmplan.motion.timing import TimingMethod, TimingResult, TimingSettings, TimingStatus, time_parameterize
from bmmplan.paths.constrained import (
    ConstrainedRequest,
    ConstrainedSettings,
    ConstraintKind,
    plan_constrained,
)
from bmmplan.paths.result import (
    MotionResult,
    MotionStatus,
    Trajectory,
    hold,
    invalid_step,
    limit_ratios,
    path_length,
)

__all__ = [
    "ConstrainedRequest",
    "ConstrainedSettings",
    "ConstraintKind",
    "MotionResult",
    "MotionStatus",
    "P2PSettings",
    "TimingMethod",
    "TimingResult",
    "TimingSettings",
    "TimingStatus",
    "Trajectory",
    "hold",
    "invalid_step",
    "limit_ratios",
    "path_length",
    "plan_constrained",
    "plan_p2p",
    "planner_names",
    "time_parameterize",
]
