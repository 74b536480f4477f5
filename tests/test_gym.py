"""`seacrane.gym`: the Gymnasium environment is the same loop as `seacrane run`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import seacrane  # noqa: E402
import seacrane.gym  # noqa: E402,F401  (registers the environments)
from seacrane.errors import SeacraneInputError  # noqa: E402
from seacrane.gym import CraneEnv, CraneVectorEnv, RewardWeights  # noqa: E402
from seacrane.loop.simulate import simulate  # noqa: E402
from seacrane.study.scenarios import load_scenario, parse_scenario, scenario_source  # noqa: E402


def test_check_env_passes():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("seacrane/Crane-v0", scenario="fig5")
    check_env(env.unwrapped, skip_render_check=True)


def _episode(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards), info


def test_the_same_seed_gives_the_same_episode_bit_for_bit():
    env = CraneEnv("exp3")
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.02, 0.02, size=(300, 1))
    a = _episode(env, 7, actions)
    b = _episode(CraneEnv("exp3"), 7, actions)
    c = _episode(env, 8, actions)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0])  # another seed: another sea and other noise


def test_reset_without_a_seed_draws_the_next_one_from_the_last_given():
    env = CraneEnv("fig6")
    env.reset(seed=3)
    first = [env.reset()[1]["seed"] for _ in range(3)]
    env.reset(seed=3)
    assert [env.reset()[1]["seed"] for _ in range(3)] == first
    assert len(set(first)) == 3


@pytest.mark.parametrize("sid", ["fig5", "exp3"])
def test_the_episode_is_the_scenario_run_with_its_seed(sid):
    # replaying the scenario's own controller's commands reproduces that run
    env = CraneEnv(sid)
    data, folder = scenario_source(sid)
    ref = simulate(parse_scenario({**data, "seed": 11}, folder=folder))
    actions = (ref["force_command"] / env.force_scale)[:, None]
    assert np.abs(actions).max() < 1.0
    obs, rewards, info = _episode(env, 11, actions)
    assert env.scenario.seed == 11
    sc = env.scenario
    assert len(obs) == len(ref.time)  # one observation per sample, t_0 … t_n
    err = ref["payload_y"] - sc.target_payload_y
    scale = np.abs(err).max()
    np.testing.assert_allclose(obs[1:, 1], np.remainder(ref["sway_theta"] - ref["ship_roll"]
                                                        + np.pi, 2 * np.pi)[1:] - np.pi,
                               atol=2e-3)  # the rope encoder: θ − φ to its resolution
    cost = ((err[1:] / sc.criteria.payload_band) ** 2
            + (ref["sway_theta"][1:] / sc.criteria.sway_band) ** 2
            + 0.1 * (ref["force_command"][:-1] / env.force_scale) ** 2)
    assert info["payload_error_m"] == pytest.approx(err[-1], abs=1e-9 * scale)
    assert rewards.sum() == pytest.approx(-cost.sum() * sc.simulation.control_period
                                          / sc.simulation.duration, rel=1e-6)


def test_a_diverging_run_terminates_with_the_penalty():
    env = CraneEnv("fig4", reward=RewardWeights(divergence_penalty=50.0))
    env.reset(seed=0)
    for _ in range(20000):
        obs, r, term, trunc, _ = env.step(np.array([1.0 if env._runner.k[0] % 200 < 100
                                                    else -1.0]))
        if term or trunc:
            break
    assert term and not trunc
    assert r <= -50.0 and np.all(np.isfinite(obs))


def test_make_vec_steps_eight_cranes():
    envs = gymnasium.make_vec("seacrane/Crane-v0", num_envs=8, vectorization_mode="sync",
                              scenario="exp3")
    obs, _ = envs.reset(seed=1)
    assert obs.shape == (8, 4)
    for _ in range(10):
        obs, r, term, trunc, _ = envs.step(np.zeros((8, 1), dtype=np.float32))
    assert obs.shape == (8, 4) and r.shape == (8,)
    assert len({tuple(o) for o in obs}) == 8  # seeds 1…8: eight seas
    envs.close()


def test_bad_arguments_are_input_errors():
    with pytest.raises(SeacraneInputError, match="3-D"):
        CraneEnv("landing")
    with pytest.raises(SeacraneInputError, match="reward.force"):
        RewardWeights(force=-1.0)
    with pytest.raises(SeacraneInputError, match="step"):
        CraneEnv("fig5").step(np.zeros(1))
    assert load_scenario("fig5").simulation.force_limit is None


def test_the_native_vector_env_is_n_single_envs_with_autoreset(tmp_path):
    # exp3 cut to 0.3 s (30 steps): every crane ends and is reset on its next step
    text = (Path(seacrane.__file__).parent / "builtin_scenarios" / "exp3.toml").read_text()
    short = tmp_path / "exp3-short.toml"
    short.write_text(text.replace("duration = 30.0", "duration = 0.3\nband_start = 0.1"))
    n = 5  # >= PARALLEL_MIN_RUNS: the parallel kernel, against one run at a time
    native = gymnasium.make_vec("seacrane/Crane-v0", num_envs=n, scenario=str(short),
                                vectorization_mode="vector_entry_point")
    sync = gymnasium.make_vec("seacrane/Crane-v0", num_envs=n, scenario=str(short),
                              vectorization_mode="sync")
    assert isinstance(native.unwrapped, CraneVectorEnv)
    a, _ = native.reset(seed=21)
    b, _ = sync.reset(seed=21)
    np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(1)
    ends = 0
    for _ in range(75):
        act = rng.uniform(-0.01, 0.01, size=(n, 1)).astype(np.float32)
        ra, rb = native.step(act), sync.step(act)
        for x, y in zip(ra[:4], rb[:4], strict=True):
            np.testing.assert_array_equal(x, y)
        ends += int(ra[3].sum())
    assert ends == 2 * n  # two episodes of 30 steps each in 75 steps (one autoreset step)
    native.close()
    sync.close()


def test_crane3d_check_env_and_replay_of_the_3d_fsmc():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("seacrane/Crane3D-v0", scenario="harmonic-3d").unwrapped
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (7,) and env.action_space.shape == (2,)
    data, folder = scenario_source("harmonic-3d")
    ref = simulate(parse_scenario({**data, "seed": 3}, folder=folder))
    actions = np.column_stack([ref["force_command"] / env.force_scales[0],
                               ref["force_x"] / env.force_scales[1]])
    assert np.abs(actions).max() < 1.0
    obs, rewards, info = _episode(env, 3, actions)
    assert len(obs) == len(ref.time)
    scale = np.ptp(ref["payload_x"])
    assert info["payload_error_x_m"] == pytest.approx(ref["payload_x"][-1] - env.target[0],
                                                      abs=1e-9 * scale)
    with pytest.raises(SeacraneInputError, match="Crane-v0"):
        CraneEnv("harmonic-3d")
    with pytest.raises(SeacraneInputError, match="controller_3d"):
        gymnasium.make("seacrane/Crane3D-v0", scenario="fig5")


@pytest.mark.parametrize("action", [np.nan, np.inf, -np.inf])
def test_a_non_finite_action_ends_the_run(action):
    """+inf was clipped to +1 and the run went on (the docstring: it ends, as NaN does)."""
    env = CraneEnv("fig5")
    env.reset(seed=0)
    _, r, term, _, info = env.step(np.array([action]))
    assert term and r <= -100.0 and info["status"] != 0


def test_steps_after_the_end_and_bad_actions_are_refused():
    env = CraneEnv("fig5")
    env.reset(seed=0)
    _, r, term, trunc, _ = env.step(np.array([np.nan]))  # a diverging command ends the run
    assert term and r <= -100.0
    with pytest.raises(SeacraneInputError, match="episode is over"):
        env.step(np.zeros(1))
    env.reset(seed=0)
    with pytest.raises(SeacraneInputError, match="action"):
        env.step("push")
    with pytest.raises(SeacraneInputError, match="action"):
        env.step(np.zeros(3))
    with pytest.raises(SeacraneInputError, match="num_envs"):
        gymnasium.make_vec("seacrane/Crane-v0", num_envs=10**7,
                           vectorization_mode="vector_entry_point", scenario="fig5")
