"""Imitation of hand-coded navigators by RecurrentTD3's recurrent actor (no RL, no critic).

- :mod:`sb3_plume.imitation.dagger`: DAgger, the navigator labelling the states the agent itself visits
  (the recipe of ``sb3_plume dagger`` and of the shipped ``rtd3_dagger_plume``).

An agent trained here copies its teacher; it is labelled as imitation everywhere a result is shown.
"""
