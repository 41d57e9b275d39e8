"""The neural planner through Python: node features, path operations, TorchScript samplers
written here (step toward the target, NaN, wrong shape, raising, random garbage), failures as
statuses, metadata checks, seeding and concurrent planning."""

from __future__ import annotations

import logging
import threading
import warnings

import numpy as np
import pytest

import simpnet
from simpnet import _core, neural

torch = pytest.importorskip("torch")
from torch import Tensor, nn  # noqa: E402


def arm(pan: float, lift: float = -1.2) -> np.ndarray:
    return np.array([pan, lift, 1.2, -1.57, -1.57, 0.0])


@pytest.fixture(scope="module")
def robot():
    return simpnet.Robot.ur5e()


@pytest.fixture(scope="module")
def open_checker(robot):
    """The table slabs and four table objects: the straight segments used below are free."""
    scene = simpnet.workspaces.generate_layout(
        "simple", {"monitor": (0.6, 0.6), "desktop": (0.25, -0.7),
                   "screwdriver_box": (0.25, 0.6), "container": (0.4, 0.0)})
    return simpnet.CollisionChecker(robot, scene)


@pytest.fixture(scope="module")
def pillar_checker(robot):
    """A pillar the wrist hits when the arm pans from -1 to +1; lifting by 0.1 rad clears it."""
    scene = simpnet.Scene()
    scene.add_box([-0.62, -0.13, 0.25], [0.12, 0.12, 0.5])
    return simpnet.CollisionChecker(robot, scene)


# ------------------------------------------------------------------ modules written for the tests

class StepToward(nn.Module):
    def __init__(self, fraction: float = 0.5):
        super().__init__()
        self.fraction = fraction

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        return q + self.fraction * (q_target - q)


class NoisyStep(nn.Module):
    """Half way to the target plus Gaussian noise (global generator, like dropout)."""

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        return q + 0.5 * (q_target - q) + 0.3 * torch.randn_like(q)


class DropoutMLP(nn.Module):
    """A small SIMPNet-shaped network: per-node MLP over features, dropout, then a (sin, cos)
    head per joint and atan2."""

    def __init__(self, dof: int = 6, features: int = 16, width: int = 64):
        super().__init__()
        self.node = nn.Sequential(nn.Linear(features, width), nn.PReLU(), nn.Dropout(0.5))
        self.body = nn.Sequential(nn.Linear(dof * width + 2 * dof, 256), nn.PReLU(), nn.Dropout(0.5),
                                  nn.Linear(256, 256), nn.PReLU(), nn.Dropout(0.5))
        self.head = nn.Linear(256, 2 * dof)
        self.dof = dof

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        b = q.size(0)
        v = self.node(node_features).reshape(b, -1)
        h = self.body(torch.cat([v, torch.sin(q), torch.cos(q_target)], dim=1))
        sc = self.head(h).reshape(b, self.dof, 2)
        return torch.atan2(sc[:, :, 0], sc[:, :, 1])


class ReturnsNaN(nn.Module):
    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        return q * float("nan")


class WrongShape(nn.Module):
    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        return q[:, :3]


class Raises(nn.Module):
    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        if q.size(0) > 0:
            raise RuntimeError("boom from the module")
        return q


class Garbage(nn.Module):
    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        return torch.rand_like(q) * 6.2 - 3.1


class Stays(nn.Module):
    """Never moves: the chains never join."""

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        return q.clone()


class CountObstacles(nn.Module):
    """Moves to the target; records the real-box count it saw in a buffer."""

    def __init__(self):
        super().__init__()
        self.register_buffer("seen", torch.zeros(2))

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        self.seen[0] = obstacle_mask.sum().to(torch.float32)
        self.seen[1] = float(obstacles.size(1))
        return q_target.clone()


def save(tmp_path, module, planner="simpnet", feature_kind=None, dof=6, name=None, **meta):
    meta_obj = neural.SamplerMetadata(planner=planner,
                                      feature_kind=feature_kind or simpnet.planners.REGISTRY[planner].feature_kind,
                                      dof=dof, robot="ur5e", **meta)
    path = tmp_path / (name or f"{type(module).__name__}-{planner}-{meta_obj.feature_kind}-{dof}.pt")
    return neural.save_sampler(module, path, meta_obj)


# ------------------------------------------------------------------ node features

def reference_features(robot, q, g):
    x, xg = robot.joint_positions(q), robot.joint_positions(g)
    d = xg - x
    return np.concatenate([x, xg, np.abs(d), np.linalg.norm(d, axis=1, keepdims=True),
                           np.stack([np.sin(q), np.cos(q), np.sin(g), np.cos(g),
                                     np.abs(np.sin(g) - np.sin(q)), np.abs(np.cos(g) - np.cos(q))], 1)], 1)


def test_node_features_match_the_definition(robot):
    rng = np.random.default_rng(0)
    q, g = rng.uniform(-3, 3, 6), rng.uniform(-3, 3, 6)
    full = _core.node_features(robot, q, g, "full")
    assert full.shape == (6, 16) and full.dtype == np.float32
    np.testing.assert_allclose(full, reference_features(robot, q, g), atol=1e-6)
    relaxed = _core.node_features(robot, q, g, "relaxed")
    np.testing.assert_array_equal(relaxed, full[:, 10:])
    assert _core.node_features(robot, q, g, "none").shape == (6, 0)
    assert [_core.feature_count(k) for k in ("full", "relaxed", "none")] == [16, 6, 0]


def test_node_features_batch(robot):
    rng = np.random.default_rng(1)
    Q, G = rng.uniform(-3, 3, (5, 6)), rng.uniform(-3, 3, (5, 6))
    batch = _core.node_features_batch(robot, Q, G, "full")
    assert batch.shape == (5, 6, 16) and batch.dtype == np.float32
    for i in range(5):
        np.testing.assert_array_equal(batch[i], _core.node_features(robot, Q[i], G[i], "full"))
    one_goal = _core.node_features_batch(robot, Q, G[0], "relaxed")
    np.testing.assert_array_equal(one_goal[3], _core.node_features(robot, Q[3], G[0], "relaxed"))


def test_node_features_misuse(robot):
    with pytest.raises(ValueError, match="kind"):
        _core.node_features(robot, np.zeros(6), np.zeros(6), "fk")
    with pytest.raises(ValueError, match="q_goal"):
        _core.node_features(robot, np.zeros(6), np.zeros(5), "full")
    with pytest.raises(ValueError, match="q"):
        _core.node_features(robot, np.full(6, np.nan), np.zeros(6), "full")
    with pytest.raises(ValueError, match="q_goal"):
        _core.node_features_batch(robot, np.zeros((4, 6)), np.zeros((3, 6)), "full")


# ------------------------------------------------------------------ path operations

def test_contraction_never_lengthens_nor_breaks(open_checker):
    rng = np.random.default_rng(3)
    seen_valid = 0
    for trial in range(20):
        a, b = arm(-0.4 + 0.02 * trial), arm(0.5 - 0.01 * trial, -1.5)
        path = np.array([a] + [a + (b - a) * k / 8 + rng.normal(0, 0.3, 6) for k in range(1, 8)] + [b])
        out = _core.contract_path(open_checker, path, 0.05)
        assert simpnet.path_length(out) <= simpnet.path_length(path) + 1e-9
        assert simpnet.path_cost(out) <= simpnet.path_cost(path) + 1e-9
        np.testing.assert_array_equal(out[0], path[0])
        np.testing.assert_array_equal(out[-1], path[-1])
        if open_checker.check_path(path, 0.05):
            seen_valid += 1
            assert open_checker.check_path(out, 0.05)
    assert seen_valid > 0


def test_drop_invalid_states(pillar_checker):
    path = np.array([arm(-1.0), arm(0.0), arm(0.5), arm(1.0)])
    out = _core.drop_invalid_states(pillar_checker, path)
    np.testing.assert_array_equal(out, path[[0, 2, 3]])
    with pytest.raises(ValueError, match="path"):
        _core.drop_invalid_states(pillar_checker, np.zeros((2, 5)))


# ------------------------------------------------------------------ TorchSampler and files

def test_sampler_file_round_trip(tmp_path):
    path = save(tmp_path, StepToward(0.25), max_obstacles=7, obstacle_encoder="concat")
    s = neural.TorchSampler(path)
    assert (s.feature_kind, s.dof, s.max_obstacles) == ("full", 6, 7)
    assert s.metadata.obstacle_encoder == "concat"
    q = np.zeros((2, 6), np.float32)
    t = np.ones((2, 6), np.float32)
    out = s(np.zeros((2, 6, 16), np.float32), q, t, np.zeros((2, 7, 6), np.float32),
            np.zeros((2, 7), bool), 3)
    assert out.dtype == np.float32 and out.shape == (2, 6)
    np.testing.assert_allclose(out, 0.25)


def test_sampler_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="model"):
        neural.TorchSampler(tmp_path / "missing.pt")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="TorchScript"):
        neural.TorchSampler(bad)
    plain = tmp_path / "plain.pt"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.jit.save(torch.jit.script(StepToward()), str(plain))
    with pytest.raises(ValueError, match="simpnet.json"):
        neural.TorchSampler(plain)
    with pytest.raises(ValueError, match="planner"):
        neural.SamplerMetadata(planner="rrt", feature_kind="full", dof=6)
    with pytest.raises(ValueError, match="feature_kind"):
        neural.SamplerMetadata(planner="simpnet", feature_kind="fk", dof=6)
    with pytest.raises(ValueError, match="unknown keys"):
        neural.SamplerMetadata.from_dict({"planner": "mpnet", "feature_kind": "none", "dof": 6, "x": 1})


def test_sampler_output_validation(tmp_path):
    args = (np.zeros((1, 6, 16), np.float32), np.zeros((1, 6), np.float32),
            np.zeros((1, 6), np.float32), np.zeros((1, 0, 6), np.float32), np.zeros((1, 0), bool))
    with pytest.raises(neural.SamplerOutputError, match="non-finite") as e:
        neural.TorchSampler(save(tmp_path, ReturnsNaN()))(*args)
    assert e.value.sampler_error == _core.SamplerErrorKind.NonFinite and int(e.value.sampler_error) == 2
    with pytest.raises(neural.SamplerOutputError, match="shape") as e:
        neural.TorchSampler(save(tmp_path, WrongShape()))(*args)
    assert e.value.sampler_error == _core.SamplerErrorKind.BadShape and int(e.value.sampler_error) == 3


def test_seeded_calls_repeat_and_restore_the_global_generator(tmp_path):
    s = neural.TorchSampler(save(tmp_path, DropoutMLP()))
    assert s.module.training  # saved in training mode: dropout on
    rng = np.random.default_rng(0)
    args = (rng.normal(size=(4, 6, 16)).astype(np.float32), rng.normal(size=(4, 6)).astype(np.float32),
            rng.normal(size=(4, 6)).astype(np.float32), np.zeros((4, 0, 6), np.float32),
            np.zeros((4, 0), bool))
    torch.manual_seed(123)
    before = torch.random.get_rng_state()
    a, b, c = s(*args, 5), s(*args, 5), s(*args, 6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert torch.equal(torch.random.get_rng_state(), before)
    det = neural.TorchSampler(s.path, dropout=False)
    np.testing.assert_array_equal(det(*args, 1), det(*args, 2))


# ------------------------------------------------------------------ planning

def test_step_module_solves_open_problems(tmp_path, open_checker):
    path = save(tmp_path, StepToward(0.5))
    for start, goal in [(arm(-1.0), arm(1.0, -1.5)), (arm(-0.6, -1.4), arm(0.3, -1.0)),
                        (arm(2.0, -1.5), arm(2.8, -1.3))]:
        r = neural.plan_neural(open_checker, start, goal, model=path, seed=1, try_direct=False)
        assert r.status == "solved" and r.success
        assert open_checker.check_path(r.path, 0.05)
        np.testing.assert_array_equal(r.path[0], start)
        np.testing.assert_array_equal(r.path[-1], goal)
        s = r.stats
        assert s["steps"] >= 1 and s["network_calls"] >= 1 and s["sampler_error"] == 0
        for key in ("replans", "fallback_used", "collision_checks", "motion_checks", "samples",
                    "direct", "sampler_time"):
            assert key in s
        assert r.planning_time > 0 and r.cost == pytest.approx(simpnet.path_cost(r.path))


def test_direct_segment_and_relaxed_and_mpnet_planners(tmp_path, open_checker):
    start, goal = arm(-1.0), arm(1.0, -1.5)
    r = neural.plan_neural(open_checker, start, goal, model=save(tmp_path, StepToward()))
    assert r.success and r.stats["direct"] == 1 and r.stats["network_calls"] == 0
    for planner in ("simpnet-relaxedfk", "mpnet", "kg-planner"):
        r = neural.plan_neural(open_checker, start, goal, planner=planner,
                               model=save(tmp_path, StepToward(), planner=planner), try_direct=False)
        assert r.success, planner
        assert open_checker.check_path(r.path)


def test_network_sees_the_obstacles_it_is_given_padded(tmp_path, open_checker):
    module = torch.jit.script(CountObstacles())
    meta = neural.SamplerMetadata(planner="mpnet", feature_kind="none", dof=6, max_obstacles=7)
    s = neural.TorchSampler(module, metadata=meta)
    # The paper's view of its workspaces (furniture hidden) is the caller's explicit choice.
    paper_view = simpnet.workspaces.network_boxes(open_checker.scene)
    r = neural.plan_neural(open_checker, arm(-1.0), arm(-0.8), planner="mpnet", model=s,
                           try_direct=False, obstacles=paper_view, proposals=1)
    assert r.success
    assert module.seen.tolist() == [4.0, 7.0]  # 4 table objects, furniture hidden, 7 slots
    # By default the network sees every obstacle: a user box named like furniture is not hidden.
    scene = simpnet.Scene()
    scene.add_box([2.0, 2.0, 0.5], [0.1, 0.1, 0.1], name="wall")
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), scene)
    neural.plan_neural(checker, arm(-1.0), arm(-0.8), planner="mpnet", model=s, try_direct=False,
                       proposals=1)
    assert module.seen.tolist() == [1.0, 7.0]
    # A shape the network cannot read is an error, not silently left out.
    scene.add_cylinder([2.0, -2.0, 0.5], 0.1, 0.3)
    with pytest.raises(ValueError, match="network reads axis-aligned boxes"):
        neural.plan_neural(simpnet.CollisionChecker(simpnet.Robot.ur5e(), scene), arm(-1.0), arm(-0.8),
                           planner="mpnet", model=s)
    r = neural.plan_neural(open_checker, arm(-1.0), arm(-0.8), planner="mpnet", model=s,
                           try_direct=False, obstacles=np.zeros((0, 6)))
    assert module.seen.tolist() == [0.0, 7.0]
    with pytest.raises(ValueError, match="at most 7"):
        neural.plan_neural(open_checker, arm(-1.0), arm(-0.8), planner="mpnet", model=s,
                           obstacles=np.ones((8, 6)))


def test_replanning_repairs_a_segment_through_a_box(pillar_checker):
    """A plain Python callable: the first proposal jumps across the pillar, later ones detour."""
    calls = {"n": 0}
    rng = np.random.default_rng(0)

    def sampler(node_features, q, q_target, obstacles, mask, seed):
        calls["n"] += 1
        if calls["n"] == 1:
            return arm(0.6)[None].astype(np.float32)
        a, b = q[0].astype(np.float64), q_target[0].astype(np.float64)
        step = a + min(1.0, 0.3 / max(1e-9, np.linalg.norm(b - a))) * (b - a)
        if not pillar_checker.check_motion(a, step):
            cands = [a + 0.3 * d / np.linalg.norm(d) for d in rng.normal(size=(60, 6))]
            free = [c for c in cands if pillar_checker.check_motion(a, c)]
            if free:
                step = min(free, key=lambda c: np.linalg.norm(c - b))
        return step[None].astype(np.float32)

    assert not pillar_checker.check_motion(arm(-1.0), arm(0.6))
    r = _core.plan_neural(pillar_checker, arm(-1.0), arm(1.0), sampler,
                                   feature_kind="relaxed", try_direct=False, seed=2)
    assert r.message == ""
    assert r.status == "solved"
    assert r.stats["replans"] >= 1
    assert pillar_checker.check_path(r.path, 0.05)


def test_fallback_joins_what_the_network_cannot(tmp_path, pillar_checker):
    path = save(tmp_path, StepToward(0.5))
    plain = neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), model=path, max_steps=20,
                               seed=3)
    assert plain.status == "failed" and plain.stats["fallback_used"] == 0
    r = neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), model=path, max_steps=20, seed=3,
                           fallback=True, fallback_time=1.0)
    assert r.success and r.stats["fallback_used"] >= 1
    assert pillar_checker.check_path(r.path, 0.05)


def test_simplify_shortens_solved_paths_and_keeps_them_valid(tmp_path, pillar_checker):
    model = save(tmp_path, NoisyStep())
    shortened = 0
    for seed in range(4):
        kwargs = dict(model=model, seed=seed, try_direct=False, backend="torchscript")
        plain = neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), **kwargs)
        short = neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), simplify=True, **kwargs)
        assert plain.success and short.success and plain.stats["simplified"] == 0
        assert short.stats["simplify_time"] > 0 and pillar_checker.check_path(short.path, 0.05)
        assert short.cost <= plain.cost + 1e-12
        np.testing.assert_array_equal(short.path[[0, -1]], plain.path[[0, -1]])
        shortened += short.stats["simplified"] == 1 and short.cost < plain.cost
    assert shortened >= 2


@pytest.mark.parametrize("module, code, text", [
    (ReturnsNaN(), 2, "non-finite"), (WrongShape(), 3, "shape"), (Raises(), 1, "boom from the module")])
def test_bad_modules_give_a_clean_failure(tmp_path, open_checker, caplog, module, code, text):
    with caplog.at_level(logging.WARNING, logger="simpnet.neural"):
        r = neural.plan_neural(open_checker, arm(-1.0), arm(1.0, -1.5), model=save(tmp_path, module),
                               try_direct=False)
    assert r.status == "failed" and not r.success
    assert r.stats["sampler_error"] == code
    assert r.path.shape == (0, 6)
    assert text in caplog.text


def test_python_callable_errors(open_checker):
    def wrong_type(*args):
        return "nope"

    r = _core.plan_neural(open_checker, arm(-1.0), arm(1.0, -1.5), wrong_type,
                                   feature_kind="none", try_direct=False)
    assert r.status == "failed" and r.stats["sampler_error"] == 3 and "sampler output" in r.message
    with pytest.raises(ValueError, match="sampler"):
        _core.plan_neural(open_checker, arm(-1.0), arm(1.0), 3, feature_kind="none")


def test_garbage_module_gives_a_valid_path_or_a_clean_status(tmp_path, pillar_checker):
    r = neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), planner="mpnet",
                           model=save(tmp_path, Garbage(), planner="mpnet"), max_steps=50,
                           replan_attempts=2, time_limit=3.0, seed=4)
    if r.success:
        assert pillar_checker.check_path(r.path, 0.05)
    else:
        assert r.status in ("failed", "timeout")


def test_time_limit_holds(tmp_path, pillar_checker):
    r = neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), planner="mpnet",
                           model=save(tmp_path, Stays(), planner="mpnet"), max_steps=10**6,
                           time_limit=0.2, seed=5)
    assert r.status == "timeout"
    assert 0.2 <= r.planning_time < 0.4


def test_endpoint_statuses(tmp_path, pillar_checker):
    path = save(tmp_path, StepToward())
    assert neural.plan_neural(pillar_checker, arm(0.0), arm(1.0), model=path).status == "invalid_start"
    assert neural.plan_neural(pillar_checker, arm(-1.0), arm(0.0), model=path).status == "invalid_goal"


def test_misuse_raises(tmp_path, open_checker, monkeypatch):
    path = save(tmp_path, StepToward())
    start, goal = arm(-1.0), arm(1.0)
    with pytest.raises(ValueError, match="not an option of NeuralPlannerOptions"):
        neural.plan_neural(open_checker, start, goal, model=path, max_step=3)
    with pytest.raises(ValueError, match="planner"):
        neural.plan_neural(open_checker, start, goal, planner="rrt-connect", model=path)
    with pytest.raises(ValueError, match="not 'mpnet'"):
        neural.plan_neural(open_checker, start, goal, planner="mpnet", model=path)
    with pytest.raises(ValueError, match="node features"):
        neural.plan_neural(open_checker, start, goal, model=save(tmp_path, StepToward(), feature_kind="relaxed"))
    with pytest.raises(ValueError, match="7 joints"):
        neural.plan_neural(open_checker, start, goal, model=save(tmp_path, StepToward(), dof=7))
    with pytest.raises(ValueError, match="seed"):
        neural.plan_neural(open_checker, start, goal, model=path, seed=-1)
    with pytest.raises(ValueError, match="time_limit"):
        neural.plan_neural(open_checker, start, goal, model=path, time_limit=0)
    with pytest.raises(ValueError, match="max_steps"):
        neural.plan_neural(open_checker, start, goal, model=path, max_steps=0)
    with pytest.raises(ValueError, match="replan_resolutions"):
        neural.plan_neural(open_checker, start, goal, model=path, replan_resolutions=[0.04, -1])
    with pytest.raises(ValueError, match="replan_resolutions"):
        neural.plan_neural(open_checker, start, goal, model=path, replan_resolutions=0.02)
    with pytest.raises(ValueError, match="proposals"):
        neural.plan_neural(open_checker, start, goal, model=path, proposals="4")
    with pytest.raises(ValueError, match="fallback"):
        neural.plan_neural(open_checker, start, goal, model=path, fallback="yes")
    with pytest.raises(ValueError, match="obstacles"):
        neural.plan_neural(open_checker, start, goal, model=path, obstacles=np.zeros((2, 5)))
    with pytest.raises(ValueError, match="start"):
        neural.plan_neural(open_checker, np.zeros(5), goal, model=path)
    with pytest.raises(FileNotFoundError, match="model"):
        neural.plan_neural(open_checker, start, goal, model=tmp_path / "nothing.pt")
    monkeypatch.setattr(simpnet.planners, "MODEL_DIRS", (tmp_path / "pkg" / "models",))
    with pytest.raises(FileNotFoundError, match="no shipped model for planner 'simpnet'"):
        neural.plan_neural(open_checker, start, goal)


def test_models_are_cached_per_file(tmp_path):
    path = save(tmp_path, StepToward())
    assert neural.load_sampler(path) is neural.load_sampler(str(path))


def test_seeded_plans_repeat(tmp_path, pillar_checker):
    path = save(tmp_path, NoisyStep())
    runs = [neural.plan_neural(pillar_checker, arm(-1.0), arm(1.0), model=path, seed=9,
                               try_direct=False, time_limit=20.0) for _ in range(2)]
    assert runs[0].status == runs[1].status
    np.testing.assert_array_equal(runs[0].path, runs[1].path)
    assert runs[0].stats["steps"] == runs[1].stats["steps"]


def test_concurrent_plans_from_four_threads(tmp_path, open_checker, pillar_checker):
    """4 threads plan at once; every result is correct and equals the same seeded plan run alone."""
    noisy = neural.TorchSampler(save(tmp_path, NoisyStep()))
    step = save(tmp_path, StepToward(0.5))
    jobs = []
    for i in range(8):
        if i % 2:
            jobs.append((pillar_checker, arm(-1.0), arm(1.0 - 0.05 * i), noisy, 100 + i))
        else:
            jobs.append((open_checker, arm(-1.0 + 0.05 * i), arm(1.0, -1.5), step, 100 + i))

    def run(job):
        checker, start, goal, model, seed = job
        return neural.plan_neural(checker, start, goal, model=model, seed=seed, try_direct=False,
                                  time_limit=30.0)

    serial = [run(job) for job in jobs]
    results: list = [None] * len(jobs)
    errors: list = []

    def worker(indices):
        try:
            for i in indices:
                results[i] = run(jobs[i])
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(range(t, len(jobs), 4),)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for job, alone, together in zip(jobs, serial, results):
        checker, start, goal = job[:3]
        assert together.status == alone.status
        if together.success:
            assert checker.check_path(together.path, 0.05)
            np.testing.assert_array_equal(together.path[0], start)
            np.testing.assert_array_equal(together.path[-1], goal)
        np.testing.assert_array_equal(together.path, alone.path)
    assert sum(r.success for r in results) >= 6


def test_simpnet_plan_dispatches_to_the_neural_planner(tmp_path, open_checker):
    if not hasattr(simpnet, "plan"):
        pytest.skip("simpnet.plan is not there yet (python/simpnet/planning.py)")
    r = simpnet.plan(arm(-1.0), arm(1.0, -1.5), open_checker.scene, planner="simpnet",
                     model=save(tmp_path, StepToward()), seed=1, try_direct=False)
    assert r.success and r.stats["network_calls"] >= 1


def test_simpnet_plan_fallback_option(tmp_path, pillar_checker):
    if not hasattr(simpnet, "plan"):
        pytest.skip("simpnet.plan is not there yet (python/simpnet/planning.py)")
    r = simpnet.plan(arm(-1.0), arm(1.0), pillar_checker.scene, planner="simpnet",
                     model=save(tmp_path, StepToward()), seed=1, max_steps=20, fallback=True)
    assert r.success and r.stats["fallback_used"] >= 1


def test_simpnet_plan_checked_steps_option(tmp_path, pillar_checker):
    """checked_steps drops the straight steps that cross the pillar (the paper's lazy search
    keeps them and fails in its rounds); neither keeps a colliding path."""
    model = save(tmp_path, StepToward())
    runs = {checked: simpnet.plan(arm(-1.0), arm(1.0), pillar_checker, planner="simpnet", model=model, seed=1,
                                  max_steps=20, replan_attempts=5, checked_steps=checked)
            for checked in (False, True)}
    assert runs[False].stats["rejected_steps"] == 0 and runs[False].stats["replans"] == 5
    assert runs[True].stats["rejected_steps"] >= 1 and runs[True].stats["replans"] == 0
    assert not runs[False].success and not runs[True].success


class EncodedStep(nn.Module):
    """StepToward with an ``encoder`` submodule: a dropout whose training flag the step reports
    (1 rad added to joint 0 when it is in training mode)."""

    def __init__(self):
        super().__init__()
        self.encoder = nn.Dropout(0.5)

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        step = q + 0.5 * (q_target - q)
        if self.encoder.training:
            step[:, 0] += 1.0
        return step


def test_encoder_dropout_reaches_the_sampler(tmp_path, open_checker):
    seen = []

    def fn(*args, **kwargs):
        seen.append(kwargs)
        return args[1] + 0.5 * (args[2] - args[1])

    for options, kwargs in (({}, {}), ({"encoder_dropout": False}, {"encoder_dropout": False})):
        seen.clear()
        r = _core.plan_neural(open_checker, arm(-1.0), arm(1.0, -1.5), fn, feature_kind="full",
                              try_direct=False, **options)
        assert r.success and seen and all(k == kwargs for k in seen)
    # simpnet.plan: the encoder without dropout by default where the module has one (TorchSampler
    # puts it in eval mode for the call), the paper's sampler where asked; a module without an
    # encoder keeps its dropout by default and refuses encoder_dropout=False by name.
    class Recording(neural.TorchSampler):
        def __call__(self, *args, **kwargs):
            seen.append(kwargs)
            return super().__call__(*args, **kwargs)

    ts = Recording(save(tmp_path, EncodedStep().train()))
    assert ts.has_obstacle_encoder
    start, goal = arm(-1.0), arm(1.0, -1.5)
    for options, kwargs in (({}, {"encoder_dropout": False}), ({"encoder_dropout": True}, {})):
        seen.clear()
        assert simpnet.plan(start, goal, open_checker, planner="simpnet", model=ts, seed=1, try_direct=False,
                            **options).success
        assert seen and all(k == kwargs for k in seen)
    inputs = [np.zeros((1, 6, 16), np.float32), start[None].astype(np.float32), goal[None].astype(np.float32),
              np.zeros((1, 1, 6), np.float32), np.ones((1, 1), bool)]
    half = 0.5 * (goal[0] - start[0])
    assert ts(*inputs, seed=0, encoder_dropout=False)[0, 0] - start[0] == pytest.approx(half, abs=1e-5)
    assert ts(*inputs, seed=0)[0, 0] - start[0] == pytest.approx(half + 1.0, abs=1e-5)
    assert ts.module.encoder.training  # restored after the call
    plain = save(tmp_path, StepToward(), obstacle_encoder="concat")
    assert simpnet.plan(start, goal, open_checker, planner="simpnet", model=plain, seed=1, try_direct=False).success
    with pytest.raises(ValueError, match="encoder_dropout: the simpnet sampler .* has no obstacle encoder"):
        simpnet.plan(start, goal, open_checker, planner="simpnet", model=plain, encoder_dropout=False)


def test_python_backend_reproduces_the_libtorch_fixture():
    """tests/torch/fixtures holds a sampler file and the proposals this backend gave for fixed
    inputs (make_fixtures.py); the libtorch test (ctest -L torch) checks it gets the same."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "torch" / "fixtures"
    lines = (root / "proposals.txt").read_text().splitlines()
    cases = 0
    for i in range(0, len(lines), 7):
        _, dropout, seed, b, dof, f, n = lines[i].split()
        b, dof, f, n = int(b), int(dof), int(f), int(n)
        arrays = [np.array(lines[i + k].split(), dtype=np.float32) for k in range(1, 7)]
        sampler = neural.TorchSampler(root / "small_sampler.pt", dropout=bool(int(dropout)))
        out = sampler(arrays[0].reshape(b, dof, f), arrays[1].reshape(b, dof), arrays[2].reshape(b, dof),
                      arrays[3].reshape(b, n, 6), arrays[4].reshape(b, n).astype(bool), int(seed))
        # The libtorch test's tolerance: float32 kernels differ by CPU (1.5e-6 on an AVX2 AMD EPYC
        # against the fixture written on an AVX-512 Xeon).
        np.testing.assert_allclose(out, arrays[5].reshape(b, dof), atol=1e-5)
        cases += 1
    assert cases == 4


def test_simpnet_plan_replans_mpnets_11_rounds_unless_told(monkeypatch, open_checker):
    """The core keeps SPEC's 5 rounds; simpnet.plan asks for MPNet's 11 where the caller does not say."""
    assert _core.NeuralPlannerOptions().replan_attempts == neural.SPEC_REPLAN_ATTEMPTS == 5
    assert neural.DEFAULT_REPLAN_ATTEMPTS == neural.MPNET_REPLAN_ROUNDS == 11
    seen = []

    def record(**kwargs):
        seen.append(kwargs)
        raise RuntimeError("recorded")

    monkeypatch.setattr(neural._core, "NeuralPlannerOptions", record)
    for options, rounds in (({}, 11), ({"replan_attempts": 5}, 5)):
        with pytest.raises(RuntimeError, match="recorded"):
            simpnet.plan(arm(-1.0), arm(1.0, -1.5), open_checker, planner="simpnet", **options)
        assert seen[-1]["replan_attempts"] == rounds
