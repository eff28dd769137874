"""RecurrentTD3 beside the RL Zoo's RecurrentPPO (``ppo_lstm``) on the Zoo's velocity-masked memory tasks.

A script: ``python benchmarks/zoo_memory_tasks.py`` trains every (algo, task, seed) through rl-zoo3's own train
entry in a subprocess (``python -m sb3_plume.zoo train`` for rtd3 with the shipped zoo_configs/rtd3.yml;
``python -m rl_zoo3.train`` for ppo_lstm with the Zoo's shipped hyperparameters), each at its config's
``n_timesteps``, then evaluates each final model the way rl-zoo3's ``enjoy`` replays it (its ``create_test_env``:
the run's saved env settings and normalisation statistics; deterministic actions) for the same number of episodes
per run. It writes a table in the Zoo's benchmark.md columns to results/zoo_memory_tasks.md (+ .json, with every
run's episodes, wall times and CPU) and the learning curves (the runs' EvalCallback evaluations, mean ± std over
seeds) to results/zoo_memory_tasks.png.

Resumable: a run whose record (``run.json`` in its folder, ``trained.json`` before its evaluation) exists is not
trained again, so an interrupted benchmark is completed by the same command; the outputs always cover every
recorded run. Select with ``--tasks``, ``--algos`` and ``--seeds``. Wall times: one core per run
(``OMP_NUM_THREADS=1``, ``--num-threads 1``).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a plain script

#: Task -> env steps between the learning curves' evaluations, per algo where it differs from the default: about
#: 5-30 points per run (a ppo_lstm point on the car costs 5 episodes of 999 steps).
TASKS = {
    "PendulumNoVel-v1": {"default": 4000},
    "MountainCarContinuousNoVel-v0": {"default": 10000, "ppo_lstm": 30000},
    "LunarLanderContinuousNoVel-v3": {"default": 20000},
}
#: Tasks whose Zoo ppo_lstm hyperparameters are published under an env id the Zoo no longer registers: the Zoo's
#: section of that id is written as a ``-conf`` file for the registered one (LunarLander moved from v2 to v3).
ZOO_PPO_LSTM_SECTION = {"LunarLanderContinuousNoVel-v3": "LunarLanderContinuousNoVel-v2"}
#: (algo, task) -> env steps instead of the config's. The Zoo gives ppo_lstm 5e6 steps on LunarLander, about
#: 100 min a run on one core here (~840 steps/s); it is run at rtd3's 3e5 steps instead, an equal budget.
BUDGETS = {("ppo_lstm", "LunarLanderContinuousNoVel-v3"): 300_000}
#: rl-zoo3's train for ppo_lstm, sb3_plume.zoo's for the others; an algo of this package runs on the tasks its
#: zoo_configs/<algo>.yml has a section for (rdpg: Pendulum only), ppo_lstm on every task (the Zoo ships them).
ALGOS = ("rtd3", "rdpg", "ppo_lstm")
#: One colour per algo in every panel of the curves.
COLOURS = {"rtd3": "C0", "rdpg": "C2", "ppo_lstm": "C1"}
#: Deterministic evaluation episodes of every final model (the same for every row).
EVAL_EPISODES = 10
#: Episodes per point of the learning curves.
CURVE_EPISODES = 5
#: Seeds of the final evaluations: far from the training seeds.
EVAL_SEED_OFFSET = 10_000
TRAINED = "trained.json"  # a finished training: its command, wall time and CPU
RECORD = "run.json"  # the same with the final model's evaluation
#: Trains the runs not yet recorded and writes the outputs from all recorded ones.
REGENERATE = "python benchmarks/zoo_memory_tasks.py"
COLUMNS = ("algo", "env_id", "mean_reward", "std_reward", "n_timesteps", "eval_timesteps", "eval_episodes")


def train_command(algo: str, env_id: str, seed: int, folder: Path, n_timesteps: int | None = None) -> list[str]:
    """rl-zoo3's own train entry for one run, logging into ``folder``; ``n_timesteps``: instead of the config's."""
    entry = ["-m", "rl_zoo3.train"] if algo == "ppo_lstm" else ["-m", "sb3_plume.zoo", "train"]
    if needs_zoo_conf(algo, env_id):
        entry += ["-conf", str(folder / "ppo_lstm.yml")]
    n_timesteps = n_timesteps or BUDGETS.get((algo, env_id))
    budget = [] if n_timesteps is None else ["-n", str(n_timesteps)]
    curve_every = TASKS[env_id].get(algo, TASKS[env_id]["default"])
    return [sys.executable, *entry, "--algo", algo, "--env", env_id, "--seed", str(seed), "-f", str(folder),
            "--eval-freq", str(curve_every), "--eval-episodes", str(CURVE_EPISODES),
            "--n-eval-envs", "1", "--num-threads", "1", *budget]


def needs_zoo_conf(algo: str, env_id: str) -> bool:
    """Whether the run trains on a ``-conf`` file written by write_zoo_ppo_lstm_conf."""
    return algo == "ppo_lstm" and env_id in ZOO_PPO_LSTM_SECTION


def write_zoo_ppo_lstm_conf(env_id: str, folder: Path) -> None:
    """The Zoo's shipped ppo_lstm hyperparameters of ``env_id``'s older id, as a ``-conf`` file for ``env_id``."""
    import rl_zoo3
    import yaml

    shipped = yaml.safe_load((Path(rl_zoo3.__file__).parent / "hyperparams" / "ppo_lstm.yml").read_text())
    section = dict(shipped[ZOO_PPO_LSTM_SECTION[env_id]])
    (folder / "ppo_lstm.yml").write_text(yaml.safe_dump({env_id: section}))


def has_section(algo: str, env_id: str) -> bool:
    """Whether the benchmark runs ``algo`` on ``env_id``: ppo_lstm everywhere, this package's algos where the zoo
    config that ``python -m sb3_plume.zoo train`` reads has hyperparameters for the task."""
    if algo == "ppo_lstm":
        return True
    from sb3_plume.zoo import missing_section, zoo_arguments

    return missing_section(zoo_arguments("train", ["--algo", algo, "--env", env_id])) is None


def run_folder(runs: Path, algo: str, env_id: str, seed: int) -> Path:
    return runs / algo / env_id / f"seed{seed}"


def experiment_folder(folder: Path, algo: str, env_id: str) -> Path:
    """Where rl-zoo3 put the run (``-f FOLDER`` -> FOLDER/algo/env_1)."""
    return folder / algo / f"{env_id}_1"


def train(algo: str, env_id: str, seed: int, folder: Path, n_timesteps: int | None = None) -> None:
    """Train one run from scratch (a folder left by an interrupted run is removed first) and record its wall time."""
    from sb3_plume.experiments.provenance import cpu_name

    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    if needs_zoo_conf(algo, env_id):
        write_zoo_ppo_lstm_conf(env_id, folder)
    command = train_command(algo, env_id, seed, folder, n_timesteps)
    environment = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    started = time.perf_counter()
    with open(folder / "train.log", "w") as log:
        subprocess.run(command, check=True, stdout=log, stderr=subprocess.STDOUT, env=environment, cwd=ROOT)
    wall = time.perf_counter() - started
    # The command as a reader reruns it from the repository root (the run folder relative to it where it is inside).
    shown = folder.resolve().relative_to(ROOT) if folder.resolve().is_relative_to(ROOT) else folder
    record = {"algo": algo, "env_id": env_id, "seed": seed, "train_wall_s": round(wall, 1), "cpu": cpu_name(),
              "command": " ".join(train_command(algo, env_id, seed, shown, n_timesteps)[1:])}
    (folder / TRAINED).write_text(json.dumps(record, indent=1))


def evaluate(algo: str, env_id: str, seed: int, folder: Path) -> dict:
    """The final model's deterministic episodes, replayed as rl-zoo3's enjoy builds its env."""
    import torch
    from rl_zoo3.utils import create_test_env, get_saved_hyperparams
    from stable_baselines3.common.evaluation import evaluate_policy

    from sb3_plume.zoo import register_algorithms

    torch.set_num_threads(1)
    algos = register_algorithms()
    experiment = experiment_folder(folder, algo, env_id)
    hyperparams, stats_path = get_saved_hyperparams(str(experiment / env_id), norm_reward=False, test_mode=True)
    env_kwargs = {}
    args_file = experiment / env_id / "args.yml"
    if args_file.is_file():
        import yaml

        env_kwargs = (yaml.load(args_file.read_text(), Loader=yaml.UnsafeLoader) or {}).get("env_kwargs") or {}
    env = create_test_env(env_id, n_envs=1, stats_path=stats_path, seed=seed + EVAL_SEED_OFFSET, log_dir=None,
                          should_render=False, hyperparams=hyperparams, env_kwargs=env_kwargs)
    model = algos[algo].load(experiment / f"{env_id}.zip", env=env, device="cpu")
    started = time.perf_counter()
    rewards, lengths = evaluate_policy(model, env, n_eval_episodes=EVAL_EPISODES, deterministic=True,
                                       return_episode_rewards=True)
    env.close()
    return {"n_timesteps": int(model.num_timesteps), "episode_rewards": [float(r) for r in rewards],
            "episode_lengths": [int(n) for n in lengths], "eval_wall_s": round(time.perf_counter() - started, 1)}


def table_rows(records: list[dict]) -> list[dict]:
    """One row per (algo, env) in the Zoo's benchmark.md columns, the episodes of all its seeds pooled (every seed
    has the same number, so the mean is the mean over seeds), plus the seeds, their means and wall times."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for record in records:
        groups.setdefault((record["algo"], record["env_id"]), []).append(record)
    rows = []
    for (algo, env_id), runs in groups.items():
        runs = sorted(runs, key=lambda r: r["seed"])
        rewards = np.concatenate([r["episode_rewards"] for r in runs])
        rows.append({
            "algo": algo, "env_id": env_id, "mean_reward": float(rewards.mean()), "std_reward": float(rewards.std()),
            "n_timesteps": max(r["n_timesteps"] for r in runs),
            "eval_timesteps": int(sum(sum(r["episode_lengths"]) for r in runs)), "eval_episodes": int(rewards.size),
            "seeds": [r["seed"] for r in runs], "seed_means": [float(np.mean(r["episode_rewards"])) for r in runs],
            "train_wall_s": [r["train_wall_s"] for r in runs], "cpu": sorted({r["cpu"] for r in runs}),
        })
    return sorted(rows, key=lambda row: (list(TASKS).index(row["env_id"]), ALGOS.index(row["algo"])))


def markdown_table(rows: list[dict]) -> str:
    """The rows as the Zoo's benchmark.md table, then the per-seed columns."""
    lines = ["|" + "|".join(COLUMNS) + "|seeds|seed means|train wall s per run|",
             "|" + "|".join(["---"] * (len(COLUMNS) + 3)) + "|"]
    for row in rows:
        cells = [row["algo"], row["env_id"], f"{row['mean_reward']:.1f}", f"{row['std_reward']:.1f}",
                 str(row["n_timesteps"]), str(row["eval_timesteps"]), str(row["eval_episodes"]),
                 " ".join(map(str, row["seeds"])), " / ".join(f"{m:.1f}" for m in row["seed_means"]),
                 " / ".join(f"{w:.0f}" for w in row["train_wall_s"])]
        lines.append("|" + "|".join(cells) + "|")
    return "\n".join(lines) + "\n"


def curves(records: list[dict], runs: Path) -> dict:
    """(env, algo) -> (timesteps, mean, std over seeds) of the runs' EvalCallback evaluations."""
    found: dict[tuple[str, str], list[tuple[np.ndarray, np.ndarray]]] = {}
    for r in records:
        path = experiment_folder(run_folder(runs, r["algo"], r["env_id"], r["seed"]), r["algo"], r["env_id"])
        if (path / "evaluations.npz").is_file():
            data = np.load(path / "evaluations.npz")
            found.setdefault((r["env_id"], r["algo"]), []).append((data["timesteps"], data["results"].mean(axis=1)))
    out = {}
    for key, seeds in found.items():
        n = min(len(t) for t, _ in seeds)  # the seeds evaluate at the same steps; an unequal tail is cut
        values = np.stack([v[:n] for _, v in seeds])
        out[key] = (seeds[0][0][:n], values.mean(axis=0), values.std(axis=0))
    return out


def plot(curve_data: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t in TASKS if any(key[0] == t for key in curve_data)]
    fig, axes = plt.subplots(1, len(tasks), figsize=(5 * len(tasks), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        for (env_id, algo), (steps, mean, std) in sorted(curve_data.items()):
            if env_id == task:
                ax.plot(steps, mean, label=algo, color=COLOURS[algo])
                ax.fill_between(steps, mean - std, mean + std, alpha=0.25, color=COLOURS[algo])
        ax.set(title=task, xlabel="timesteps", ylabel=f"deterministic return ({CURVE_EPISODES} episodes)")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def budgets_shown() -> str:
    shown = (f"{algo} on {env_id} at {steps:.0e} steps" for (algo, env_id), steps in BUDGETS.items())
    return ", ".join(shown).replace("e+0", "e")


def write_outputs(records: list[dict], runs: Path, out: Path, command: str) -> None:
    rows = table_rows(records)
    cpus = sorted({r["cpu"] for r in records})
    header = (f"# RecurrentTD3 and the RL Zoo's RecurrentPPO on the Zoo's memory tasks\n\n"
              f"`{REGENERATE}` (every recorded run; this file written by `{command}`; CPU: {', '.join(cpus)}; "
              f"one core per run). "
              f"Each row: {EVAL_EPISODES} deterministic episodes per seed of the final model, replayed as rl-zoo3's "
              f"enjoy builds its env, pooled over the seeds; rtd3 and rdpg with zoo_configs/rtd3.yml and rdpg.yml, "
              f"ppo_lstm with the Zoo's shipped hyperparameters (on LunarLander those of its v2 id), each at its "
              f"config's n_timesteps except {budgets_shown()}. Wall time: training "
              f"(with its {CURVE_EPISODES}-episode curve evaluations), per run in seed order.\n\n")
    out.with_suffix(".md").write_text(header + markdown_table(rows))
    curve_data = curves(records, runs)
    curve_table = {f"{algo} {env_id}": {"timesteps": steps.tolist(), "mean": mean.tolist(), "std": std.tolist()}
                   for (env_id, algo), (steps, mean, std) in sorted(curve_data.items())}
    out.with_suffix(".json").write_text(json.dumps({"command": REGENERATE, "written_by": command, "cpu": cpus,
                                                    "rows": rows, "curves": curve_table, "runs": records}, indent=1))
    if curve_data:
        plot(curve_data, out.with_suffix(".png"))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    parser.add_argument("--algos", nargs="+", default=list(ALGOS), choices=list(ALGOS))
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--runs", type=Path, default=ROOT / "runs" / "zoo_memory_tasks", help="run folders")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "zoo_memory_tasks",
                        help="outputs OUT.md, OUT.json, OUT.png")
    parser.add_argument("--n-timesteps", type=int, help="every run's budget instead of its config's (a smoke test)")
    args = parser.parse_args(argv)
    # Tasks outer, then seeds: a benchmark cut short has whole tasks done, and every algo at its first seeds.
    for env_id in args.tasks:
        algos = [algo for algo in args.algos if has_section(algo, env_id)]
        for seed in args.seeds:
            for algo in algos:
                folder = run_folder(args.runs, algo, env_id, seed)
                if (folder / RECORD).is_file():
                    continue
                if not (folder / TRAINED).is_file():
                    print(f"training {algo} on {env_id}, seed {seed}", flush=True)
                    train(algo, env_id, seed, folder, args.n_timesteps)
                record = {**json.loads((folder / TRAINED).read_text()), **evaluate(algo, env_id, seed, folder)}
                (folder / RECORD).write_text(json.dumps(record, indent=1))
                print(f"  {algo} {env_id} seed {seed}: {np.mean(record['episode_rewards']):.1f} "
                      f"in {record['train_wall_s']:.0f} s", flush=True)
    records = [json.loads(p.read_text()) for p in sorted(args.runs.glob(f"*/*/seed*/{RECORD}"))]
    records = [r for r in records if r["algo"] in ALGOS and r["env_id"] in TASKS]
    command = REGENERATE + " " + " ".join(argv if argv is not None else sys.argv[1:])
    write_outputs(records, args.runs, args.out, command.strip())


if __name__ == "__main__":
    main()
