"""Trains a PPO policy (stable-baselines3, CPU) on the tuning seed's worlds and scores it like a
planner on a held-out seed, beside the paper's FLC (docs/learning.md).

    pip install "./crates/pybind[rl]"
    python examples/train_ppo.py [--steps 1000000] [--envs 16] [--seed 1000] [--test-seed 9000]
                                 [--runs 50] [--out ppo]

Training flies environments of master seed ``--seed`` (the tuning seed: never a report seed),
density moderate, with the default reward and the ``"paper"`` observation, normalised by
SB3's VecNormalize. Evaluation is ``fuzzypilot.gym.evaluate`` on ``--runs`` environments per
density of ``--test-seed``: the study's rows with planner name ``policy``, and the FLC's rows
from ``fp.montecarlo`` on the same environments. Writes OUT/model.zip, OUT/vecnormalize.pkl,
OUT/curve.csv and OUT/curve.png (the training curve: episode return and the share of episodes
that reach the target, per rollout), OUT/table.txt (the printed tables) and OUT/runs.csv.
"""

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import fuzzypilot as fp
from fuzzypilot import gym as fg
from fuzzypilot.sb3 import vec_env


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--test-seed", type=int, default=9000)
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--out", default="ppo")
    a = ap.parse_args()
    if a.seed == a.test_seed:
        raise SystemExit("--seed and --test-seed must differ: the policy is scored on worlds it never saw")
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    env = VecNormalize(VecMonitor(vec_env(a.envs, seed=a.seed, density="moderate")),
                       gamma=0.999)
    curve = []

    class Curve(BaseCallback):
        """Per rollout: the episodes that ended, their mean return, the share that reached."""

        def __init__(self):
            super().__init__()
            self.ret, self.reached = [], []

        def _on_step(self):
            for info in self.locals["infos"]:
                if "episode" in info:
                    self.ret.append(info["episode"]["r"])
                    self.reached.append(info.get("outcome") == "reached")
            return True

        def _on_rollout_end(self):
            if self.ret:
                curve.append((self.num_timesteps, len(self.ret), float(np.mean(self.ret)),
                              float(np.mean(self.reached))))
                self.ret, self.reached = [], []

    model = PPO("MlpPolicy", env, n_steps=512, batch_size=2048, gamma=0.999, gae_lambda=0.95,
                learning_rate=3e-4, ent_coef=0.0, seed=a.seed, device="cpu", verbose=0)
    t0 = time.time()
    model.learn(a.steps, callback=Curve(), progress_bar=False)
    train_s = time.time() - t0
    model.save(out / "model.zip")
    env.save(str(out / "vecnormalize.pkl"))
    with open(out / "curve.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["timesteps", "episodes", "mean_return", "reached_share"])
        w.writerows(curve)
    env.training = False

    def policy(obs, info):
        return model.predict(env.normalize_obs(obs), deterministic=True)[0]

    t1 = time.time()
    scored = fg.evaluate(policy, runs=a.runs, seed=a.test_seed)
    flc = fp.montecarlo(runs=a.runs, seed=a.test_seed, planners=["flc"])
    eval_s = time.time() - t1
    import pandas as pd

    rows = pd.concat([scored.runs, flc.runs[flc.runs["planner"] == "flc"]], ignore_index=True)
    rows.to_csv(out / "runs.csv", index=False)
    text = (f"PPO, {a.steps} steps on seed {a.seed} (moderate, {a.envs} environments) in "
            f"{train_s:.0f} s; scored on seed {a.test_seed}, {a.runs} per density, in {eval_s:.0f} s\n\n"
            + scored.tables + "\n" + flc.tables)
    (out / "table.txt").write_text(text)
    print(text)
    plt = fp.plot._plt()
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    c = np.array(curve) if curve else np.zeros((0, 4))
    ax[0].plot(c[:, 0], c[:, 2])
    ax[0].set_xlabel("env steps")
    ax[0].set_ylabel("mean episode return")
    ax[1].plot(c[:, 0], 100 * c[:, 3])
    ax[1].set_xlabel("env steps")
    ax[1].set_ylabel("episodes reaching the target (%)")
    fig.suptitle(f"PPO on tuning seed {a.seed} (moderate)")
    fig.tight_layout()
    fig.savefig(out / "curve.png", dpi=110)


if __name__ == "__main__":
    main()
