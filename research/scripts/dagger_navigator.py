"""DAgger: teach a RecurrentTD3 actor a navigator on the agent's own rollouts (no RL, no critic update).

    python research/scripts/dagger_navigator.py --out runs/dagger_surge_cast_seed0 [--method surge-cast]
        [--expert-kwargs '{"wall_margin": 6}']
        [--config research/configs/rtd3_recipe.yml] [--init MODEL.zip] [--zeta-range 2 5] [--random-source]
        [--wind-angle-range LOW HIGH] [--max-episode-seconds S]
        [--iterations 6] [--episodes 200] [--steps 1000] [--seed 0]
        [--exit-weight W [--exit-window 30]]

The same job as ``sb3_plume dagger`` (:mod:`sb3_plume.cli.dagger`, which documents every option), with the
defaults of the earlier imitation experiments (``PROBE_DEFAULTS``: surge-cast as specified, ``rtd3_recipe.yml``,
zeta in [2, 5], 6 rounds of 200 rollouts, 1000 fitting steps, no weighting), so that the commands recorded in
``research/records/imitation`` and ``research/findings/imitation.md`` still mean what they meant (except those of
the removed options --polish-steps, --wall-weight, --self-imitation-rounds and --no-dagger, which never helped;
git history has them). ``sb3_plume dagger`` defaults to the shipped imitation agent's recipe instead.
Writes OUT/model.zip, OUT/round<i>.zip after every round and OUT/dagger.json.
"""

from __future__ import annotations

import argparse
import shlex
import sys

from sb3_plume.cli.dagger import PROBE_DEFAULTS, add_arguments, prepare, train


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, PROBE_DEFAULTS)
    args = parser.parse_args()
    try:
        job = prepare(args)
    except ValueError as exc:
        parser.error(str(exc))
    return train(job, "python research/scripts/dagger_navigator.py " + shlex.join(sys.argv[1:]))


if __name__ == "__main__":
    raise SystemExit(main())
