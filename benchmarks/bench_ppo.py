"""Train stable-baselines3 PPO on ``seacrane/Crane-v0`` for a fixed budget and score it
against the paper's FSMC and LQR on the same seeds, with the same reward::

    pip install '.[gym]' stable-baselines3
    python benchmarks/bench_ppo.py --out ppo           # fig5, 200 000 steps
    python benchmarks/bench_ppo.py --steps 20000 --out ppo-quick

A benchmark, not a test: training is stochastic and slow. The policy observes what the
environment gives (the sensors: trolley error, rope angle, roll, time) stacked over the
last 4 control periods (velocities are not measured: a memoryless policy could not see
them); its action is the trolley force. FSMC and LQR are scored by replaying their own
runs' commands through the environment (`tests/test_gym.py` shows that this reproduces
their runs), so every contender meets the same plant, seeds and reward. Printed and
written to ``OUT/ppo.md``: the mean return and the payload and sway bands after
``band_start`` of each contender on each evaluation seed; ``OUT/learning_curve.png``:
the mean episode return against the training steps, with the FSMC's and LQR's returns
as lines. Everything is from this one run (commit, date, load printed).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time
from pathlib import Path

import gymnasium
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import seacrane.gym  # noqa: E402,F401
from seacrane.gym import CraneEnv  # noqa: E402
from seacrane.loop.metrics import compute_all  # noqa: E402
from seacrane.loop.simulate import simulate  # noqa: E402
from seacrane.study.scenarios import parse_scenario, scenario_source  # noqa: E402

STACK = 4


def _replay(sid: str, controller: str, seed: int) -> tuple[float, dict]:
    """The return of ``controller``'s own run of ``sid`` with ``seed`` through the env."""
    data, folder = scenario_source(sid)
    run = simulate(parse_scenario({**data, "seed": seed}, folder=folder), controller)
    env = CraneEnv(sid)
    env.reset(seed=seed)
    total = 0.0
    for f in run["force_command"]:
        _, r, term, trunc, _ = env.step(np.array([f / env.force_scale]))
        total += r
        if term or trunc:
            break
    return total, compute_all(run)


def _policy_episode(model, sid: str, seed: int) -> tuple[float, dict]:
    env = gymnasium.wrappers.FrameStackObservation(CraneEnv(sid), STACK)
    obs, _ = env.reset(seed=seed)
    total, done = 0.0, False
    forces = []
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, _ = env.step(action)
        forces.append(float(np.clip(action[0], -1, 1)) * env.unwrapped.force_scale)
        total += r
        done = term or trunc
    metrics = env.unwrapped._runner.metrics()[0]
    return total, metrics


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="fig5")
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--seeds", type=int, default=5, help="evaluation seeds 1000 ...")
    parser.add_argument("--train-seed", type=int, default=0)
    parser.add_argument("--out", default="ppo")
    args = parser.parse_args()
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    root = Path(__file__).resolve().parents[1]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root,
                            capture_output=True, text=True).stdout.strip()
    head = (f"PPO on seacrane/Crane-v0 ({args.scenario}), {args.steps} steps, commit {commit}, "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load "
            f"{os.getloadavg()[0]:.2f}")
    print(head)

    class Curve(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.points: list[tuple[int, float]] = []

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", []):
                if "episode" in info:
                    self.points.append((self.num_timesteps, float(info["episode"]["r"])))
            return True

    envs = make_vec_env(lambda: gymnasium.wrappers.FrameStackObservation(
        CraneEnv(args.scenario), STACK), n_envs=4, seed=args.train_seed)
    model = PPO("MlpPolicy", envs, seed=args.train_seed, verbose=0, n_steps=1024,
                batch_size=256, gamma=0.995)
    curve = Curve()
    cpu, wall = time.process_time(), time.perf_counter()
    model.learn(total_timesteps=args.steps, callback=curve)
    train_wall, train_cpu = time.perf_counter() - wall, time.process_time() - cpu
    seeds = [1000 + i for i in range(args.seeds)]
    rows = []
    for name in ("ppo", "fsmc", "lqr"):
        for s in seeds:
            ret, m = (_policy_episode(model, args.scenario, s) if name == "ppo"
                      else _replay(args.scenario, name, s))
            rows.append((name, s, ret, m["payload_band_m"], m["sway_band_rad"]))
    lines = [f"# {head}", "", f"training: {train_wall:.0f} s wall, {train_cpu:.0f} s CPU", "",
             "| controller | seed | return | payload band [m] | sway band [rad] |",
             "|---|---|---|---|---|"]
    lines += [f"| {n} | {s} | {r:.4g} | {b:.4g} | {w:.4g} |" for n, s, r, b, w in rows]
    for name in ("ppo", "fsmc", "lqr"):
        rs = [r for n, _, r, _, _ in rows if n == name]
        bs = [b for n, _, _, b, _ in rows if n == name]
        lines.append(f"\n{name}: mean return {np.mean(rs):.4g}, mean payload band "
                     f"{np.nanmean(bs):.4g} m")
    text = "\n".join(lines) + "\n"
    (out / "ppo.md").write_text(text)
    print(text)
    fig, ax = plt.subplots(figsize=(7, 4))
    if curve.points:
        steps, rets = np.array(curve.points).T
        ax.plot(steps, rets, ".", alpha=0.3, label="PPO episodes")
        if len(rets) >= 10:
            k = max(len(rets) // 20, 5)
            ax.plot(steps[k - 1:], np.convolve(rets, np.ones(k) / k, "valid"),
                    label=f"PPO, mean of {k}")
    for name, style in (("fsmc", "--"), ("lqr", ":")):
        mean = np.mean([r for n, _, r, _, _ in rows if n == name])
        ax.axhline(mean, ls=style, color="k", label=f"{name.upper()}: {mean:.3g} (same reward)")
    ax.set_xlabel("training steps (control periods)")
    ax.set_ylabel("episode return")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(top=0.0)  # every return is a cost: <= 0
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"PPO on {args.scenario}: learning curve against FSMC and LQR")
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    print(f"wrote {out / 'ppo.md'} and {out / 'learning_curve.png'}")


if __name__ == "__main__":
    main()
