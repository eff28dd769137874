"""RecurrentTD3 on a POMDP: the RL Zoo's PendulumNoVel-v1 (Pendulum-v1 with its angular velocity read as 0).

Without memory the velocity cannot be known; the LSTM recovers it from the history of observations and
actions. This is the Zoo's own command with the shipped hyperparameters (the ``PendulumNoVel-v1`` section of
zoo_configs/rtd3.yml, a starting point for any POMDP with a Box action)::

    python examples/recurrent_td3_masked_pendulum.py -f logs     # = python -m sb3_plume.zoo train --algo rtd3
                                                                  #   --env PendulumNoVel-v1 -f logs
    python -m sb3_plume.zoo enjoy --algo rtd3 --env PendulumNoVel-v1 -f logs

Any other rl-zoo3 train argument passes through (``-n 8000`` for a shorter run, ``--seed 1``). RecurrentTD3 beside
the Zoo's RecurrentPPO on this task and MountainCarContinuousNoVel-v0, 3 seeds each: results/zoo_memory_tasks.md
(``python benchmarks/zoo_memory_tasks.py``).
"""

import sys

from sb3_plume.zoo import main

if __name__ == "__main__":
    sys.exit(main(["train", "--algo", "rtd3", "--env", "PendulumNoVel-v1", *sys.argv[1:]]))
