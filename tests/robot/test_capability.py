"""Capability maps: coverage of FK poses, queries, direction bins, the on-disk cache."""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from bmmplan.geometry import Pose
from bmmplan.robot.agents import Agent
from bmmplan.robot.capability import (
    CapabilityMap,
    CapabilitySettings,
    DirectionBins,
    Grid,
    cache_dir,
    load,
    load_or_build,
    read_meta,
)
from bmmplan.robot.capability.lookup import interpolate, padded_table, wrist_offset, wrist_points
from bmmplan.robot.ik import arm_chain
from bmmplan.robot.robot import Robot

COARSE = CapabilitySettings(voxel=0.1, directions=40, samples=600_000, turns=24, threshold=0.5, seed=3)


@pytest.fixture(scope="module")
def coarse_map(robot: Robot) -> CapabilityMap:
    """A coarse map of the right arm, built once for the module (no cache)."""
    return CapabilityMap.build(robot, Agent.RIGHT, COARSE)


@pytest.fixture
def tmp_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A private cache directory through BMMPLAN_CACHE_DIR."""
    monkeypatch.setenv("BMMPLAN_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def fk_poses(robot: Robot, arm: Agent, n: int, seed: int) -> np.ndarray:
    """End-effector poses in the mount frame of random joint vectors within limits, (n, 4, 4)."""
    chain = arm_chain(robot, arm, robot.model.createData())
    assert chain is not None
    idx = list(robot.indices(arm))
    rng = np.random.default_rng(seed)
    return chain.matrices(rng.uniform(robot.lower[idx], robot.upper[idx], (n, len(idx))))


def test_map_calls_fk_poses_reachable(robot: Robot, coarse_map: CapabilityMap) -> None:
    """At least 95% of poses reached by random joint vectors are reachable on the map."""
    reachable, index = coarse_map.query(fk_poses(robot, Agent.RIGHT, 4000, seed=11))
    assert reachable.mean() >= 0.95
    assert np.all((index >= 0.0) & (index <= 1.0)) and index[reachable].min() > 0.0


def test_wrist_point_moves_with_the_first_four_joints_only(robot: Robot) -> None:
    """The iiwa's wrist point (0.206 m behind the tip) stays put when joints 5 to 7 turn."""
    chain = arm_chain(robot, Agent.RIGHT, robot.model.createData())
    assert chain is not None
    offset = wrist_offset(chain)
    assert np.allclose(offset, [0.0, 0.0, 0.206], atol=1e-12)
    idx = list(robot.indices(Agent.RIGHT))
    rng = np.random.default_rng(17)
    qs = rng.uniform(robot.lower[idx], robot.upper[idx], (100, len(idx)))
    turned = qs.copy()
    turned[:, 4:] = rng.uniform(robot.lower[idx][4:], robot.upper[idx][4:], (100, 3))
    a, b = wrist_points(chain.matrices(qs), offset), wrist_points(chain.matrices(turned), offset)
    assert np.abs(a - b).max() < 1e-9


def test_interpolation_meets_the_scores_at_voxel_centres_and_is_linear_between() -> None:
    """Trilinear interpolation returns a voxel's score at its centre, means halfway, zero beyond the grid."""
    grid = Grid(np.array([0.0, 0.0, 0.0]), 0.1, (3, 4, 5))
    rng = np.random.default_rng(18)
    scores = rng.integers(0, 256, (grid.size, 6)).astype(np.uint8)
    table = padded_table(scores, grid)
    centres = grid.centres()
    cells = rng.integers(0, 6, grid.size)
    at_centres = interpolate(table, grid, centres, cells)
    assert np.allclose(at_centres, scores[np.arange(grid.size), cells])
    step = np.array([0.0, 0.0, 0.05])  # halfway to the next voxel along z
    inner = np.flatnonzero(np.arange(grid.size) % grid.shape[2] < grid.shape[2] - 1)
    halfway = interpolate(table, grid, centres[inner] + step, cells[inner])
    expected = 0.5 * (scores[inner, cells[inner]].astype(float) + scores[inner + 1, cells[inner]])
    assert np.allclose(halfway, expected)
    beyond = interpolate(table, grid, np.array([[-0.2, 0.1, 0.1], [0.1, 0.5, 0.1]]), np.array([0, 1]))
    assert np.all(beyond == 0.0)


def test_far_poses_are_unreachable(coarse_map: CapabilityMap) -> None:
    """Poses beyond the arm's reach (2-5 m from the mount) are unreachable, index 0."""
    rng = np.random.default_rng(12)
    poses = []
    for _ in range(200):
        direction = rng.normal(size=3)
        position = direction / np.linalg.norm(direction) * rng.uniform(2.0, 5.0)
        poses.append(Pose.from_xyz_rpy(*position, *rng.uniform(-3, 3, 3)).matrix())
    reachable, index = coarse_map.query(np.array(poses))
    assert not reachable.any() and np.all(index == 0.0)


def test_query_world_equals_query_in_mount(robot: Robot, coarse_map: CapabilityMap) -> None:
    """query_world at a base pose gives the same answers as query on the mount-frame poses."""
    rng = np.random.default_rng(13)
    q = robot.put(robot.home, Agent.BASE, np.array([0.7, -0.4, 1.1]))
    mount = robot.mount_pose(q, Agent.RIGHT)
    in_mount = fk_poses(robot, Agent.RIGHT, 50, seed=13)
    in_mount[::2, :3, 3] += rng.uniform(-0.3, 0.3, (25, 3))
    world = [mount * Pose.from_matrix(m).to_se3() for m in in_mount]
    a_reach, a_index = coarse_map.query_world(q, world)
    b_reach, b_index = coarse_map.query(in_mount)
    assert np.array_equal(a_reach, b_reach) and np.allclose(a_index, b_index)


def test_direction_bins_cover_the_sphere() -> None:
    """Bin centres fall in their own bin; the bin count is close to the request; all bins are used."""
    bins = DirectionBins(200, np.array([0.0, 0.0, 1.0]))
    centres = bins.centres()
    assert abs(bins.count - 200) <= 10
    assert np.array_equal(bins.index(centres), np.arange(bins.count))
    rng = np.random.default_rng(14)
    dirs = rng.normal(size=(20000, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    assert len(np.unique(bins.index(dirs))) == bins.count


def test_roll_bins_split_cells_and_still_cover_fk_poses(robot: Robot) -> None:
    """With 4 roll bins each direction has 4 cells, and FK poses are still >= 90% reachable."""
    settings = CapabilitySettings(
        voxel=0.15, directions=30, roll_bins=4, samples=1_500_000, turns=48, threshold=0.5, seed=4
    )
    cap = CapabilityMap.build(robot, Agent.LEFT, settings)
    assert cap.score.shape[1] == cap.bins.count * 4
    reachable, _ = cap.query(fk_poses(robot, Agent.LEFT, 2000, seed=15))
    assert reachable.mean() >= 0.9


def test_progress_reaches_one(robot: Robot) -> None:
    """The build reports increasing progress up to 1."""
    seen: list[float] = []
    CapabilityMap.build(
        robot,
        Agent.LEFT,
        CapabilitySettings(voxel=0.15, directions=20, samples=100_000, turns=10),
        seen.append,
    )
    assert seen == sorted(seen) and seen[-1] == 1.0


def test_cache_is_reused(robot: Robot, tmp_cache: Path) -> None:
    """The second load_or_build reads the cached file and gives the same map."""
    first = load_or_build(robot, Agent.RIGHT, COARSE)
    assert first.source == "built"
    path = CapabilityMap.cache_path(robot, Agent.RIGHT, COARSE)
    assert path.parent == tmp_cache == cache_dir() and path.is_file()
    second = load_or_build(robot, Agent.RIGHT, COARSE)
    assert second.source == "cache"
    assert np.array_equal(first.score, second.score) and np.array_equal(first.reachable, second.reachable)


def test_the_other_arm_shares_the_loaded_arrays(robot: Robot, tmp_cache: Path) -> None:
    """One file read per process: the left arm's map shares the right's arrays and answers
    as a map read on its own does; the same arm again is the same map."""
    load_or_build(robot, Agent.RIGHT, COARSE)  # built and cached
    right = load_or_build(robot, Agent.RIGHT, COARSE)
    assert right.source == "cache"
    assert load_or_build(robot, Agent.RIGHT, COARSE) is right
    left = load_or_build(robot, Agent.LEFT, COARSE)
    assert left.score is right.score and left.arm is Agent.LEFT
    path = CapabilityMap.cache_path(robot, Agent.LEFT, COARSE)
    alone = load(path, robot, Agent.LEFT, COARSE.threshold)
    rng = np.random.default_rng(3)
    q = robot.home
    targets = [robot.ee_pose(robot.random_configuration(rng), Agent.LEFT) for _ in range(20)]
    for a, b in zip(left.query_world(q, targets), alone.query_world(q, targets), strict=True):
        assert np.array_equal(a, b)


def test_cache_key_follows_the_arm_model_not_the_threshold(robot: Robot) -> None:
    """Both bmm17 arms (same chain and limits) share a key; the query threshold does not change it."""
    key = CapabilityMap.cache_key(robot, Agent.LEFT, COARSE)
    assert key == CapabilityMap.cache_key(robot, Agent.RIGHT, COARSE)
    assert key == CapabilityMap.cache_key(
        robot, Agent.LEFT, CapabilitySettings(**{**COARSE.__dict__, "threshold": 0.9})
    )
    assert key != CapabilityMap.cache_key(
        robot, Agent.LEFT, CapabilitySettings(**{**COARSE.__dict__, "voxel": 0.12})
    )


def test_cache_is_rebuilt_when_the_robot_changes(robot: Robot, tmp_path: Path, tmp_cache: Path) -> None:
    """A robot with a longer right forearm gets a new key and a fresh build, not the old map."""
    load_or_build(robot, Agent.RIGHT, COARSE)
    data = tmp_path / "robot"
    with resources.as_file(resources.files("bmmplan.robot") / "data") as src:
        shutil.copytree(src, data)
    urdf = data / "bmm17.urdf"
    text = urdf.read_text()
    marker = '<joint name="right_joint_4"'
    head, tail = text.split(marker)
    urdf.write_text(head + marker + tail.replace('xyz="0.0 0.0 0.4"', 'xyz="0.0 0.0 0.45"', 1))
    changed = Robot.load(data / "bmm17.yaml")
    assert changed.model_hash != robot.model_hash
    rebuilt = load_or_build(changed, Agent.RIGHT, COARSE)
    assert rebuilt.source == "built"
    assert CapabilityMap.cache_path(changed, Agent.RIGHT, COARSE) != CapabilityMap.cache_path(
        robot, Agent.RIGHT, COARSE
    )
    assert load_or_build(changed, Agent.LEFT, COARSE).source == "cache"  # left arm unchanged


def test_corrupt_cache_file_is_rebuilt(robot: Robot, tmp_cache: Path) -> None:
    """An unreadable cache file is replaced by a new build instead of failing."""
    path = CapabilityMap.cache_path(robot, Agent.RIGHT, COARSE)
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not a map")
    cap = load_or_build(robot, Agent.RIGHT, COARSE)
    assert cap.source == "built"
    assert read_meta(path)["arm"] == "right"


def test_single_pose_query_matches_the_batched_one(robot: Robot, coarse_map: CapabilityMap) -> None:
    """query_one and query_world on a few targets agree with the batched query, pose by pose."""
    rng = np.random.default_rng(16)
    poses = fk_poses(robot, Agent.RIGHT, 300, seed=16)
    poses[::3, :3, 3] += rng.uniform(-0.4, 0.4, (100, 3))
    reach, index = coarse_map.query(poses)
    singles = [coarse_map.query_one(Pose.from_matrix(p).to_se3()) for p in poses]
    assert [s[0] for s in singles] == reach.tolist()
    assert np.allclose([s[1] for s in singles], index)
    q = robot.put(robot.home, Agent.BASE, np.array([-0.3, 0.8, -2.0]))
    mount = robot.mount_pose(q, Agent.RIGHT)
    few = [mount * Pose.from_matrix(p).to_se3() for p in poses[:3]]
    world_reach, _ = coarse_map.query_world(q, few)
    assert world_reach.tolist() == reach[:3].tolist()


def test_cli_info_lists_cached_maps(robot: Robot, tmp_cache: Path) -> None:
    """'bmmplan capmap info' says the cache is empty, then lists a map once one is cached."""
    from typer.testing import CliRunner

    from bmmplan.cli import app

    runner = CliRunner()
    empty = runner.invoke(app, ["capmap", "info"])
    assert empty.exit_code == 0 and "no capability maps cached" in empty.output
    load_or_build(robot, Agent.LEFT, COARSE)
    listed = runner.invoke(app, ["capmap", "info"])
    assert listed.exit_code == 0 and "bmm17" in listed.output and "left" in listed.output
