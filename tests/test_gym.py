"""quadgait.gym: the Gymnasium environments. Gymnasium's own checker, the documented reset
rebuilt from a Simulator, the reward rebuilt from the states, the vector env against n
single envs bit for bit through autoresets, the energy rule as a policy, and every error
path."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import quadgait as qg  # noqa: E402
import quadgait.gym as qgym  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

SLOT = {s[0]: i for i, s in enumerate(qg.State.layout())}
OBS = {s[0]: i for i, s in enumerate(qgym.OBSERVATION)}
TWO_PI = 2.0 * math.pi


@pytest.mark.parametrize("task", ["speed", "gait"])
def test_gymnasiums_checker_passes(task: str) -> None:
    with warnings.catch_warnings():
        # The checker's advice (unbounded observations, a Box action in m/s rather than
        # [-1, 1]) is advice: the checks themselves raise.
        warnings.simplefilter("ignore", UserWarning)
        check_env(qgym.QuadrupedEnv(task=task), skip_render_check=True)
        check_env(gym.make(qgym.ENV_ID, task=task).unwrapped, skip_render_check=True)


def test_the_registered_ids_make_the_env_and_the_native_vector_env() -> None:
    env = gym.make("quadgait/Quadruped-v0", task="gait", episode_duration=1.0)
    assert isinstance(env.unwrapped, qgym.QuadrupedEnv)
    venv = gym.make_vec("quadgait/Quadruped-v0", num_envs=3, task="gait",
                        vectorization_mode="vector_entry_point")
    assert isinstance(venv, qgym.QuadrupedVectorEnv) and venv.num_envs == 3
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, len(qgym.OBSERVATION)) and obs.dtype == np.float64
    assert venv.observation_space.contains(obs)
    assert venv.single_action_space == gym.spaces.Discrete(3)


def documented_start(env: qgym.QuadrupedEnv, seed: int) -> qg.Simulator:
    """The reset of the module doc, rebuilt with a Simulator and numpy's default_rng (the
    generator Gymnasium seeds): targets first, then the perturbation."""
    rng = np.random.default_rng(seed)
    n_targets = math.ceil(10.0 / 2.5) + 1  # the segment boundaries
    targets = rng.uniform(0.5, 10.0, size=n_targets)
    dphi = rng.uniform(-0.05, 0.05, size=4)
    du = rng.uniform(-0.02, 0.02)
    dvy, dpsi = rng.uniform(-0.02, 0.02, size=2)
    up = [u for u, _ in qg.Simulator().model.predicted_switch_speeds]
    gait = next((g for g, u in enumerate(up) if u is not None and targets[0] < u), 2)
    sim = qg.Simulator(gait=gait, speed=targets[0])
    d = sim.state.to_dict()
    phase = d["controller"]["cpg"]["phase"]
    d["controller"]["cpg"]["phase"] = [(p + e) % TWO_PI for p, e in zip(phase, dphi)]
    vel = d["plant"]["velocity"]
    d["plant"]["velocity"] = [vel[0] * (1.0 + du), vel[1] + dvy, vel[2] + dpsi]
    sim.state = qg.State.from_dict(d)
    sim.speed = float(targets[0])
    return sim, targets


@pytest.mark.parametrize("seed", [0, 7, 12345])
def test_reset_draws_the_documented_start_from_the_seed(seed: int) -> None:
    env = qgym.QuadrupedEnv(task="speed")
    obs, info = env.reset(seed=seed)
    sim, targets = documented_start(env, seed)
    assert env.get_state().tobytes() == sim.get_state().tobytes()
    assert obs[OBS["target_speed"]] == targets[0]
    assert info["time"] == 0.0 and info["halted"] is None
    # Seeds reproduce; another seed gives another start.
    again, _ = qgym.QuadrupedEnv(task="speed").reset(seed=seed)
    other, _ = qgym.QuadrupedEnv(task="speed").reset(seed=seed + 1)
    assert again.tobytes() == obs.tobytes() and other.tobytes() != obs.tobytes()


def test_a_seeded_episode_replays_bit_for_bit() -> None:
    def episode(seed: int) -> list[bytes]:
        env = qgym.QuadrupedEnv(task="gait", episode_duration=0.5)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        out = []
        while True:
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            out.append(obs.tobytes() + np.float64(r).tobytes())
            if term or trunc:
                return out
    a, b = episode(3), episode(3)
    assert a == b and len(a) == 500


def test_the_reward_is_the_documented_sum_rebuilt_from_the_states() -> None:
    p = qg.Params()
    m, g = p.body.mass, p.body.gravity
    for task, (ew, sw) in [("speed", (0.0, 1.0)), ("gait", (1.0, 0.1))]:
        env = qgym.QuadrupedEnv(task=task, frame_skip=5, healthy_reward=0.7)
        obs, _ = env.reset(seed=1)
        for k in range(200):
            target = obs[OBS["target_speed"]]
            before = env.get_state()
            action = np.array([target]) if task == "speed" else env.rule_action()
            obs, r, term, trunc, info = env.step(action)
            after = env.get_state()
            energy = after[SLOT["energy_model"]] - before[SLOT["energy_model"]]
            elapsed = after[SLOT["time"]] - before[SLOT["time"]]
            assert elapsed == pytest.approx(5 * p.dt, rel=1e-9)
            cot = energy / (m * g * max(target, 0.1) * elapsed)
            v = after[SLOT["Xdot"]]
            assert r == pytest.approx(0.7 - ew * cot - sw * (v - target) ** 2, rel=1e-12, abs=1e-12)
            assert not term


def test_the_energy_rule_as_a_gait_policy_is_the_speed_task_commanded_at_the_target() -> None:
    # The same seed, so the same targets and start: the speed env commanded with the
    # target, its gaits chosen by the rule inside the step, and the gait env driven by
    # rule_action() (the rule's choice read before the step): the same run, bit for bit.
    kw = dict(energy_weight=0.0, speed_weight=1.0, episode_duration=6.0,
              segment_duration=1.5, target_speed=(0.5, 7.0))
    speed = qgym.QuadrupedEnv(task="speed", **kw)
    gait = qgym.QuadrupedEnv(task="gait", **kw)
    so, _ = speed.reset(seed=11)
    go, _ = gait.reset(seed=11)
    switches = 0
    while True:
        so, sr, st, str_, sinfo = speed.step(np.array([so[OBS["target_speed"]]]))
        go, gr, gt, gtr, ginfo = gait.step(gait.rule_action())
        assert so.tobytes() == go.tobytes() and sr == gr and (st, str_) == (gt, gtr)
        switches += sinfo["switched"]
        if st or str_:
            break
    assert speed.get_state().tobytes() == gait.get_state().tobytes()
    assert switches >= 1


def test_a_gait_action_switches_with_the_rules_kick_and_dwell() -> None:
    env = qgym.QuadrupedEnv(task="gait", target_speed=(3.0, 3.0), phase_noise=0.0,
                            speed_noise=0.0, velocity_noise=0.0)
    obs, _ = env.reset(seed=0)
    assert obs[OBS["gait"]] == 1  # 3 m/s is a trot
    obs, *_, info = env.step(2)
    assert info["switched"] and info["gait"] == 2 == obs[OBS["gait"]]
    period = qg.Simulator(gait="gallop").model.periods[2]
    assert obs[OBS["dwell"]] == pytest.approx(period, abs=2e-3)
    # Back to the trot at once: held for the dwell, then switched.
    steps = 0
    while True:
        obs, *_, info = env.step(1)
        steps += 1
        if info["switched"]:
            break
    assert obs[OBS["gait"]] == 1
    assert steps * 1e-3 == pytest.approx(period, abs=2e-3)


def test_a_slip_terminates_the_episode_and_a_further_step_raises() -> None:
    env = qgym.QuadrupedEnv(task="gait", params=qg.Params(friction=0.02))
    env.reset(seed=1)
    for _ in range(2000):
        obs, r, term, trunc, info = env.step(env.rule_action())
        if term:
            break
    assert term and not trunc and info["halted"].startswith("slip")
    assert r <= 0.0  # no healthy reward on the falling step
    with pytest.raises(qg.SimulationError):
        env.step(1)
    env.reset(seed=1)
    env.step(1)


def singles_run(n: int, seed: int, actions: np.ndarray, kw: dict, params: list) -> list:
    """n single envs, env i reset with seed + i and reset again when its episode ends,
    as the vector env's next-step autoreset: the step after an end is the reset."""
    envs = [qgym.QuadrupedEnv(params=params[i], **kw) for i in range(n)]
    obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]
    done = [False] * n
    rows = []
    for a in actions:
        step = []
        for i, e in enumerate(envs):
            if done[i]:
                o, _ = e.reset()
                r, term, trunc = 0.0, False, False
            else:
                o, r, term, trunc, _ = e.step(a[i])
            done[i] = term or trunc
            step.append((o, r, term, trunc))
        rows.append(step)
    return rows, obs


@pytest.mark.parametrize("task", ["speed", "gait"])
def test_the_vector_env_is_n_single_envs_bit_for_bit_through_autoresets(task: str) -> None:
    # 50 envs (stepped over threads, from 48), episodes of 40 steps, some envs slipping early
    # (low friction): truncations and terminations, and the resets after them.
    n, seed = 50, 5
    kw = dict(task=task, episode_duration=0.08, frame_skip=2, segment_duration=0.03)
    params = [qg.Params(friction=0.05) if i % 4 == 0 else qg.Params() for i in range(n)]
    venv = qgym.QuadrupedVectorEnv(n, params=params, **kw)
    venv.action_space.seed(9)
    actions = np.array([venv.action_space.sample() for _ in range(130)])
    if task == "speed":
        actions = actions.reshape(130, n)
    rows, obs0 = singles_run(n, seed, actions, kw, params)
    vobs, _ = venv.reset(seed=seed)
    assert vobs.tobytes() == np.array(obs0).tobytes()
    ends = {"term": 0, "trunc": 0}
    for k, a in enumerate(actions):
        o, r, term, trunc, _ = venv.step(a)
        so = np.array([x[0] for x in rows[k]])
        assert o.tobytes() == so.tobytes(), k
        assert r.tobytes() == np.array([x[1] for x in rows[k]]).tobytes(), k
        assert list(term) == [x[2] for x in rows[k]]
        assert list(trunc) == [x[3] for x in rows[k]]
        ends["term"] += int(term.sum())
        ends["trunc"] += int(trunc.sum())
    assert ends["term"] > 0 and ends["trunc"] > 0


def test_a_terminated_env_does_not_poison_the_others() -> None:
    n = 50
    params = [qg.Params(friction=0.02) if i == 4 else qg.Params() for i in range(n)]
    venv = qgym.QuadrupedVectorEnv(n, task="gait", params=params)
    ref = qgym.QuadrupedVectorEnv(n, task="gait")
    venv.reset(seed=2)
    ref.reset(seed=2)
    acts = np.ones(n, dtype=np.int64)
    seen = False
    for _ in range(400):
        o, r, term, trunc, _ = venv.step(acts)
        ro, rr, *_ = ref.step(acts)
        seen |= bool(term[4])
        keep = np.arange(n) != 4
        assert o[keep].tobytes() == ro[keep].tobytes() and np.isfinite(o).all()
    assert seen


@pytest.mark.parametrize(
    "task, action, field",
    [
        ("speed", np.array([math.nan]), "action"),
        ("speed", np.array([-0.5]), "action"),
        ("speed", np.array([13.0]), "action"),
        ("speed", np.array([1.0, 2.0]), "action"),
        ("gait", 3, "action"),
        ("gait", -1, "action"),
        ("gait", 1.5, "action"),
        ("gait", math.nan, "action"),
    ],
)
def test_bad_actions_raise_a_param_error_and_change_nothing(task: str, action, field: str) -> None:
    env = qgym.QuadrupedEnv(task=task)
    env.reset(seed=0)
    before = env.get_state().tobytes()
    with pytest.raises(qg.ParamError) as e:
        env.step(action)
    assert e.value.field == field and "action" in str(e.value)
    assert env.get_state().tobytes() == before
    with pytest.raises(TypeError, match="action"):
        env.step("trot")


def test_bad_vector_actions_name_the_member_and_change_nothing() -> None:
    venv = qgym.QuadrupedVectorEnv(4, task="gait")
    venv.reset(seed=0)
    before = [venv.get_state(i).tobytes() for i in range(4)]
    for bad, field in [
        (np.array([1, 1, 7, 1]), "actions[2]"),
        (np.array([1.0, math.nan, 1.0, 1.0]), "actions[1]"),
        (np.ones(3), "actions"),
        (np.ones((4, 2)), "actions"),
    ]:
        with pytest.raises(qg.ParamError) as e:
            venv.step(bad)
        assert e.value.field == field
    assert [venv.get_state(i).tobytes() for i in range(4)] == before


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: qgym.QuadrupedVectorEnv(0), "num_envs"),
        (lambda: qgym.QuadrupedVectorEnv(3, params=[qg.Params()] * 2), "params"),
        (lambda: qgym.QuadrupedEnv(task="run"), "task"),
        (lambda: qgym.QuadrupedEnv(frame_skip=0), "frame_skip"),
        (lambda: qgym.QuadrupedEnv(episode_duration=-1.0), "episode_duration"),
        (lambda: qgym.QuadrupedEnv(segment_duration=math.nan), "segment_duration"),
        (lambda: qgym.QuadrupedEnv(target_speed=(5.0, 1.0)), "target_speed"),
        (lambda: qgym.QuadrupedEnv(max_speed=0.0), "max_speed"),
        (lambda: qgym.QuadrupedEnv(phase_noise=-0.1), "phase_noise"),
        (lambda: qgym.QuadrupedEnv(energy_weight=math.inf), "energy_weight"),
    ],
)
def test_bad_settings_raise_a_param_error_naming_the_argument(make, field: str) -> None:
    with pytest.raises(qg.ParamError) as e:
        make()
    assert e.value.field == field and field in str(e.value)


def test_stepping_before_reset_and_bad_seeds_are_refused() -> None:
    with pytest.raises(gym.error.ResetNeeded):
        qgym.QuadrupedEnv().step(np.array([1.0]))
    venv = qgym.QuadrupedVectorEnv(2)
    with pytest.raises(gym.error.ResetNeeded):
        venv.step(np.ones((2, 1)))
    with pytest.raises(qg.ParamError) as e:
        venv.reset(seed=[1, 2, 3])
    assert e.value.field == "seed"
    with pytest.raises(TypeError, match="frame_skip"):
        qgym.QuadrupedEnv(frame_skip=2.5)


def test_docs_python_md_lists_the_observation_and_the_settings_as_the_code_has_them() -> None:
    import inspect
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "PYTHON.md").read_text()
    text = text[text.index("## Batches and Gymnasium"):]
    rows = re.findall(r"^\| (\d+) \| `(\w+)` \| ([^|]+) \| ([^|]+) \|$", text, re.M)
    assert [(int(i), n, u.strip(), d.strip()) for i, n, u, d in rows] == [
        (i, n, u, d) for i, (n, u, d) in enumerate(qgym.OBSERVATION)
    ]
    settings = dict(re.findall(r"^\| `(\w+)` \| ([^|]+) \|", text, re.M))
    sig = inspect.signature(qgym._Settings.__init__).parameters
    documented = {k for k in sig if k not in ("self", "params", "num_envs")}
    assert documented <= set(settings)
    for name in documented:
        default = sig[name].default
        shown = settings[name].strip()
        if name == "task":
            continue
        if default is None:
            assert "speed:" in shown and "gait:" in shown, name
        elif isinstance(default, tuple):
            assert shown.startswith(str(default)), name
        else:
            assert float(shown.split()[0]) == float(default), name


def test_the_target_ramps_linearly_between_the_drawn_boundary_values() -> None:
    env = qgym.QuadrupedEnv(task="gait", episode_duration=0.05, segment_duration=0.01)
    obs, _ = env.reset(seed=4)
    targets = np.random.default_rng(4).uniform(0.5, 10.0, size=6)  # 5 segments of 10 steps
    seen = [obs[OBS["target_speed"]]]
    while True:
        obs, _, term, trunc, _ = env.step(env.rule_action())
        seen.append(obs[OBS["target_speed"]])
        if term or trunc:
            break
    assert len(seen) == 51
    for k, t in enumerate(seen):
        i, f = divmod(k, 10)
        want = targets[5] if i >= 5 else targets[i] + (targets[i + 1] - targets[i]) * (f / 10)
        assert t == pytest.approx(want, rel=1e-15), k
