"""Why an agent fails: outcomes on the validation protocol next to a reference method, trial by trial.

    python research/scripts/failure_modes.py [--model pretrained:rtd3_plume] [--method rtd3] [--reference infotaxis] \
        [--zeta 5] [--episodes 100] [--seed 20000] [--source X Y] [--plots 12] \
        [--out results/failure_modes_zeta5.md]

Both methods run the same trials (random start and random source per trial, 400 s, trial seeds from
``--seed``: the validation protocol of ``sb3_plume validate``; ``--source X Y`` fixes the source).
Each trial of the agent is put in one class: "found"; "no plume" (the env's zigzag pre-search used the whole
trial without a detection, so the agent never acted); "timeout" and "left area" after the agent took over,
split by whether the reference found the source in that trial. Writes the Markdown table, a JSON with every
trial, and a PNG with the trajectories of the first ``--plots`` failures that the reference won (agent red,
reference blue).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from collections import Counter
from pathlib import Path

from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec


def trial_class(record, max_seconds: float) -> str:
    """The failure class of one trial of the agent (see the module docstring)."""
    if record.success:
        return "found"
    if record.presearch_seconds >= max_seconds - 1e-6:
        return "no plume"
    return record.outcome.replace("_", " ")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="pretrained:rtd3_plume")
    parser.add_argument("--method", default="rtd3")
    parser.add_argument("--reference", default="infotaxis")
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=20_000)
    parser.add_argument("--source", nargs=2, type=float, default=None, metavar=("X", "Y"),
                        help="a fixed source (m) instead of a random one per trial (random starts stay)")
    parser.add_argument("--plots", type=int, default=12)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("results/failure_modes_zeta5.md"))
    args = parser.parse_args()

    source = None if args.source is None else tuple(args.source)
    config = EvaluationConfig(episodes=args.episodes, zeta=args.zeta, start=None, source=source, seed=args.seed,
                              workers=args.workers, progress=False, keep_trajectories=True)
    agent = evaluate(PolicySpec(args.method, model_path=args.model), config, method=args.method).trials
    reference = evaluate(PolicySpec(args.reference), config, method=args.reference).trials
    classes = [trial_class(a, config.max_seconds) for a in agent]
    counts = Counter((c, r.success) for c, r in zip(classes, reference, strict=True))

    command = "python research/scripts/failure_modes.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    rows = []
    for name in ("found", "no plume", "timeout", "left area", "diverged"):
        total = sum(n for (c, _), n in counts.items() if c == name)
        rows.append(f"| {name} | {total} | {counts.get((name, True), 0)} | {counts.get((name, False), 0)} |")
    lines = [f"# Failure modes of `{args.model}` at zeta = {args.zeta:g}", "", f"Command: `{command}`", "",
             ("Validation protocol: random start and random source per trial" if source is None else
              f"Random start per trial, source fixed at ({source[0]:g}, {source[1]:g}) m")
             + f", 400 s, {args.episodes} trials, trial seeds from {args.seed}; the reference ({args.reference}) runs "
             "the same trials.", "",
             f"| outcome of the agent | trials | {args.reference} found the source | {args.reference} failed |",
             "|---|---|---|---|", *rows, "",
             f"{args.reference}: {sum(r.success for r in reference)}/{args.episodes} found. \"no plume\": the zigzag "
             "pre-search of the learned agents' protocol never met the plume, so the agent never acted; the reference "
             "runs its own search from the first step.", ""]
    lost = [i for i, (c, r) in enumerate(zip(classes, reference, strict=True))
            if c in ("timeout", "left area") and r.success]
    if lost and args.plots > 0:
        png = args.out.with_suffix(".png")
        plot_trajectories([agent[i] for i in lost[:args.plots]], [reference[i] for i in lost[:args.plots]],
                          args.method, args.reference, png)
        lines += [f"`{png.name}`: the first {min(len(lost), args.plots)} trials the agent lost after taking over and "
                  f"the reference won (agent red, {args.reference} blue; star: source, dot: start).", ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    trials = [{"index": a.index, "seed": a.seed, "class": c, "end_time": a.end_time, "start": a.start,
               "source": a.source, "reference_success": r.success, "reference_end_time": r.end_time}
              for a, c, r in zip(agent, classes, reference, strict=True)]
    args.out.with_suffix(".json").write_text(json.dumps({"command": command, "trials": trials}, indent=1))
    print("\n".join(lines))
    return 0


def plot_trajectories(agent, reference, method: str, reference_name: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from sb3_plume.simulator import PlumeConfig

    (x0, x1), (y0, y1) = PlumeConfig().x_range, PlumeConfig().y_range
    cols = 4
    rows = (len(agent) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    for ax in axes.flat[len(agent):]:
        ax.axis("off")
    for ax, a, r in zip(axes.flat, agent, reference, strict=False):
        for record, colour, name in ((a, "tab:red", method), (r, "tab:blue", reference_name)):
            path_xy = np.asarray(record.trajectory)
            ax.plot(path_xy[:, 0], path_xy[:, 1], color=colour, lw=0.8,
                    label=f"{name}: {record.outcome.replace('_', ' ')}, {record.end_time:.0f} s")
        ax.plot(*a.source, "k*", ms=10)
        ax.plot(*a.start, "o", color="tab:green", ms=5)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_title(f"trial {a.index}", fontsize=9)
        ax.legend(fontsize=6, loc="lower left")
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
