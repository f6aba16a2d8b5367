"""The solution files: ``solution.json`` and ``trajectory.csv``, written atomically.

The format is documented in ``docs/solution-format.md``. Everything a reader
needs to check or replay a plan is in the file: joint names, the sampled
trajectory, the schedule, the segments with what each one holds, and the grasp
and release events with the objects' world poses.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from bmmplan.assignment.tree import AssignmentTree
from bmmplan.motion.bound import PlanBound
from bmmplan.plan import Plan, TimedSegment
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.search_result import SearchResult
from bmmplan.world.state import WorldState

FORMAT = "bmmplan-solution/1"


@contextlib.contextmanager
def atomic_write(path: Path, mode: str = "w") -> Iterator[Any]:
    """Write to a temporary file beside ``path`` and rename it over ``path`` at the end.

    A run killed half-way leaves the old file (or none), never a half-written one.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; give it the usual mode
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _held(state: WorldState, problem: Problem) -> list[dict[str, Any]]:
    return [
        {
            "object": a.name,
            "arm": a.arm.value,
            "holders": sorted(x.value for x in a.holding_arms()),
            "ee_to_object": a.ee_to_object.as_list(),
        }
        for a in state.attachments(problem)
    ]


def events(plan: Plan, problem: Problem) -> list[dict[str, Any]]:
    """Grasp and release events, in time order, with the object's world pose.

    They are the changes of what the segments carry: held objects and what
    rests on them (which the carrying arm takes along). A segment's world holds
    from its start until the next segment starts (segments overlap where tasks
    run in parallel).
    """
    out: list[dict[str, Any]] = []
    prev: dict[str, frozenset[Agent]] = {}
    prev_state: WorldState | None = None
    marks = [(s.start, s.state) for s in plan.segments] + [(plan.cost, plan.final_state)]
    for t, state in marks:
        now = {a.name: a.holding_arms() for a in state.attachments(problem)}
        for name, arms in prev.items():
            if name not in now or now[name] != arms:
                out.append(_event(t, "release", name, arms, state))
        for name, arms in now.items():
            if name not in prev or prev[name] != arms:
                out.append(_event(t, "grasp", name, arms, prev_state or state))
        prev, prev_state = now, state
    return out


def _event(t: float, kind: str, name: str, arms: frozenset[Agent], state: WorldState) -> dict[str, Any]:
    return {
        "time": t,
        "type": kind,
        "object": name,
        "arms": sorted(a.value for a in arms),
        "pose": state.pose(name).as_list(),
    }


def timeline(plan: Plan) -> dict[str, list[dict[str, Any]]]:
    """Per agent, the tasks it is in, in time order: each task's span and the segments that move it."""
    out: dict[str, list[dict[str, Any]]] = {}
    for agent in Agent:
        rows = []
        for r in plan.schedule:
            if agent.value not in r.agents.split("+"):
                continue
            moving = [
                i
                for i, s in enumerate(plan.segments)
                if s.segment.task == r.task and agent.value in s.segment.agents.split("+")
            ]
            rows.append({"task": r.task, "start": r.start, "end": r.end, "segments": moving})
        out[agent.value] = rows
    return out


def execution(plan: Plan) -> dict[str, Any]:
    """The plan's execution time, laid out as it runs and end to end."""
    return {
        "layout": "parallel" if plan.parallel else "sequential",
        "time_s": plan.cost,
        "sequential_time_s": plan.sequential_time,
        "speedup": plan.sequential_time / plan.cost if plan.cost > 0 else 1.0,
    }


def _segment(seg: TimedSegment, problem: Problem) -> dict[str, Any]:
    s = seg.segment
    return {
        "task": s.task,
        "kind": s.kind.value,
        "agents": s.agents,
        "planner": s.planner,
        "window": seg.window,
        "start": seg.start,
        "end": seg.end,
        "held": _held(seg.state, problem),
    }


def solution_dict(
    result: SearchResult, problem: Problem, robot: Robot, mode: str, seed: int
) -> dict[str, Any]:
    """Everything about a search's outcome as plain JSON data."""
    plan = result.plan
    out: dict[str, Any] = {
        "format": FORMAT,
        "problem": {"name": problem.name, "source": problem.source, "robot": problem.robot},
        "mode": mode,
        "seed": seed,
        "status": result.status.value,
        "windows": [{"index": w.index, "tasks": list(w.tasks)} for w in result.windows],
        "stats": {
            **result.stats,
            "first_plan_s": result.first_plan_s,
            "plans_found": result.plans_found,
            "improve_assignments": result.improve_assignments,
        },
    }
    out["trees"] = [tree_dict(t) for t in result.trees]
    if result.report is not None:
        out["report"] = {
            "tasks": result.report.tasks,
            "last_motion_failure": result.report.last_motion_failure,
            "restarts": result.report.restarts,
            "causes": list(result.report.causes),
        }
    if plan is None:
        return out
    traj = plan.trajectory
    out.update(
        {
            "cost_s": plan.cost,
            **_bound(plan, result.bound),
            "first_plan": {
                "found_s": result.first_plan_s,
                **({"cost_s": result.first_plan.cost} if result.first_plan is not None else {}),
                **(_bound(result.first_plan, result.first_bound) if result.first_plan is not None else {}),
            },
            "joint_names": list(robot.joint_names),
            "assignments": [
                {"task": r.task, "agents": r.agents, "grip_arms": list(r.grip_arms), "window": r.window}
                for r in plan.schedule
            ],
            "schedule": [
                {"task": r.task, "agents": r.agents, "start": r.start, "end": r.end} for r in plan.schedule
            ],
            "execution": execution(plan),
            "timeline": timeline(plan),
            "segments": [_segment(s, problem) for s in plan.segments],
            "events": events(plan, problem),
            "objects": {
                o.name: {"initial": o.pose.as_list(), "final": plan.final_state.pose(o.name).as_list()}
                for o in problem.objects
            },
            "trajectory": {
                "times": traj.times.tolist(),
                "positions": traj.positions.tolist(),
                "velocities": traj.velocities.tolist(),
                "accelerations": traj.accelerations.tolist(),
            },
            "agents": {
                a.value: {
                    "joints": [robot.joint_names[i] for i in robot.indices(a)],
                    "positions": traj.positions[:, list(robot.indices(a))].tolist(),
                }
                for a in Agent
            },
        }
    )
    return out


def _bound(plan: Plan, bound: PlanBound | None) -> dict[str, Any]:
    """A plan's lower bound and its ratio, as data (nothing when it was not computed)."""
    if bound is None:
        return {}
    return {
        "lower_bound_s": bound.value,
        "bound_ratio": bound.ratio(plan.cost),
        "lower_bound": {"critical_tasks": list(bound.critical_tasks), "agents_s": bound.agents},
    }


def tree_dict(tree: AssignmentTree) -> dict[str, Any]:
    """One window's assignment tree as data: every node with its parent, status and reason."""
    return {
        "window": tree.window.index,
        "tasks": list(tree.window.tasks),
        "nodes": [
            {
                "id": n.id,
                "parent": n.parent.id if n.parent is not None else None,
                "task": n.task,
                "agents": n.agent_set.name if n.agent_set is not None else None,
                "depth": n.depth,
                "status": n.status.value,
                "rule": n.reason.rule.value if n.reason is not None else None,
                "reason": n.reason.detail if n.reason is not None else None,
                "travel_s": n.travel_s,
            }
            for n in tree.nodes
        ],
    }


def write_solution(data: dict[str, Any], out_dir: Path) -> list[Path]:
    """Write ``solution.json`` and, for a solved run, ``trajectory.csv``; returns the paths."""
    paths = [out_dir / "solution.json"]
    with atomic_write(paths[0]) as f:
        json.dump(data, f, indent=1)
    if "trajectory" in data and data.get("status") == "solved":  # never a trajectory to run that is invalid
        paths.append(out_dir / "trajectory.csv")
        with atomic_write(paths[1]) as f:
            writer = csv.writer(f)
            writer.writerow(["time", *data["joint_names"]])
            for t, q in zip(data["trajectory"]["times"], data["trajectory"]["positions"], strict=True):
                writer.writerow([f"{t:.6f}", *(f"{v:.9f}" for v in q)])
    return paths
