"""DAgger for RecurrentTD3's actor: a hand-coded navigator labels the states the agent itself visits.

Cloning a navigator from its own episodes copies it on the
states it visits, but a copy's small errors take it to states the navigator never visited, where it
was never taught (the compounding error of behaviour cloning; research/findings/imitation.md: cloned
surge-cast finds the source 91/100 times at zeta 2 on the Table and 61/100 at zeta 5, surge-cast 100
and 94). DAgger (Ross, Gordon & Bagnell 2011) closes that gap: roll out the current policy, ask the
expert what it would have done at every step of those rollouts, add the labelled steps to one growing
dataset and fit the policy to all of it, again and again.

A navigator can label any trajectory because its state is a function of what the robot sensed (``info``
without the source, the same stream the evaluation feeds it): it *shadows* the agent's episode, updating
its surge and cast timers from the agent's detections, and its action at each step is the label. At
each step the executed action is the expert's with probability ``expert_probability`` (DAgger's beta)
and the agent's otherwise; the agent's memory always advances with the executed action, as it would at
test time.

The fit is supervised (mean squared error between the actor's tanh output and the label, masked to
the real steps of whole zero-padded episodes, so memory starts from an empty history exactly as in
``predict``); critics are not touched. :func:`dagger` alternates rollouts and fits.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th

from sb3_plume.checks import require_integer
from sb3_plume.experiments.evaluation import presearch_outcome
from sb3_plume.seeding import episode_seed
from sb3_plume.simulator import PlumeInstabilityError

#: Env index of the DAgger rollouts' reset seeds (training envs use 0 … n_envs - 1).
DAGGER_ENV_INDEX = 2000


@dataclass(frozen=True)
class RelabelledEpisode:
    """One rollout with the expert's labels. Actions and labels are scaled to [-1, 1] like the actor's output.

    :param observations: (T + 1, obs_dim) observations o_0 … o_T
    :param actions: (T, action_dim) executed actions (what the agent's memory read)
    :param labels: (T, action_dim) the expert's action at each step
    :param success: the episode ended at the source
    :param weights: (T,) weight of each step in the fit, or None for 1 everywhere
    :param final_info: the env's ``info`` after the last step (where and how the episode ended), or None
    """

    observations: np.ndarray
    actions: np.ndarray
    labels: np.ndarray
    success: bool
    weights: np.ndarray | None = None
    final_info: dict[str, Any] | None = None


def weight_tail(episode: RelabelledEpisode, weight: float, window: int) -> RelabelledEpisode:
    """The episode with its last ``window`` steps weighted ``weight`` times (on top of any step weights).

    Aimed at rollouts that ended in a failure an imitation error caused at the end (e.g. leaving the area): the
    labels of the steps just before it say how to avoid it, and they are rare in the dataset.
    """
    if not (math.isfinite(weight) and weight > 0):
        raise ValueError(f"tail weight={weight!r} must be a positive finite number (1 = unweighted)")
    require_integer("tail window", window, 1, 10**6)
    steps = len(episode.actions)
    weights = np.ones(steps, np.float32) if episode.weights is None else episode.weights.copy()
    weights[max(0, steps - window):] *= weight
    return replace(episode, weights=weights)


def left_area(plume_config, episode: RelabelledEpisode) -> bool:
    """Whether a rollout ended outside the area (``final_info``'s position beyond a wall)."""
    if episode.success or episode.final_info is None:
        return False
    return not plume_config.contains(episode.final_info["position"])


def exit_reweight(plume_config, weight: float, window: int) -> Callable[[RelabelledEpisode], RelabelledEpisode]:
    """A :func:`dagger` ``reweight``: the last ``window`` steps of a rollout that left the area weigh ``weight``.

    The teacher's labels there say how the exit would have been avoided, and a student exits in a few per cent of
    its rollouts, so those labels weigh little in an unweighted fit. It weights only the
    approaches that went wrong, not every step near a wall (weighting every step near a wall did not help).
    """
    def reweight(episode: RelabelledEpisode) -> RelabelledEpisode:
        return weight_tail(episode, weight, window) if left_area(plume_config, episode) else episode
    return reweight


def rollout_relabelled(model, expert, env: gym.Env, seeds: Sequence[int], expert_probability: float,
                       rng: np.random.Generator, action_noise_std: float = 0.0) -> list[RelabelledEpisode]:
    """One episode per reset seed, acting with the expert's action with probability ``expert_probability``
    per step and the model's otherwise, every step labelled by the expert.

    :param model: a RecurrentTD3 (or RDPG) model; its actor acts deterministically
    :param expert: an object with ``reset(obs, info)`` and ``act(obs, info) -> env action`` (a
        :class:`~sb3_plume.experiments.policies.NavigatorPolicy`), called at every step so its state
        follows the executed trajectory
    :param env: a single Gymnasium env with the model's spaces
    :param action_noise_std: std of Gaussian noise added to the model's (scaled, [-1, 1]) action when it acts,
        clipped back to [-1, 1]; 0 = deterministic
    :return: one episode per seed; one whose pre-search ended the trial (see :func:`presearch_outcome`) has no
        steps, and ``success`` says whether the pre-search reached the source, as the evaluation scores it. A
        seed whose plume diverged (``PlumeInstabilityError``, possible near zeta 7) is left out
    """
    if not (0.0 <= expert_probability <= 1.0):
        raise ValueError(f"expert_probability={expert_probability!r} must be in [0, 1]")
    if not (0.0 <= action_noise_std <= 2.0):
        raise ValueError(f"action_noise_std={action_noise_std!r} must be in [0, 2] (scaled action units)")
    for name in ("observation_space", "action_space"):
        env_shape, model_shape = getattr(env, name).shape, getattr(model, name).shape
        if env_shape != model_shape:
            raise ValueError(f"the env's {name} has shape {env_shape} but the model's has {model_shape}: build the "
                             "env in the wrapper stack the model was trained with (e.g. ObservePosition)")
    policy = model.policy
    policy.set_training_mode(False)
    action_dim = int(np.prod(model.action_space.shape))
    episodes = []
    for seed in seeds:
        try:
            episodes.append(_relabelled_episode(env, policy, expert, int(seed), expert_probability, rng,
                                                action_noise_std, action_dim))
        except PlumeInstabilityError:
            # At zeta near 7 the wind scheme can diverge in a gust (docs/simulator.md): that rollout's states are
            # not physical, so it is dropped and the next seed runs (its reset starts the plume afresh).
            continue
    return episodes


def _relabelled_episode(env, policy, expert, seed: int, expert_probability: float, rng: np.random.Generator,
                        action_noise_std: float, action_dim: int) -> RelabelledEpisode:
    """One episode of :func:`rollout_relabelled` (raises ``PlumeInstabilityError`` if the plume diverges)."""
    obs, info = env.reset(seed=seed)
    expert.reset(obs, info)
    states = policy.initial_state(1)
    observations, actions, labels = [obs], [], []
    # A pre-search that ended the trial (it reached the source, or ran out of time, mostly before any
    # detection) leaves the agent nothing to do: the evaluation scores the trial at reset, so the rollout ends
    # there too, with no steps to learn from (going on would label states the agent never meets in a trial, by a
    # teacher that has never tracked).
    presearch = presearch_outcome(env, info)
    terminated = truncated = presearch is not None
    while not (terminated or truncated):
        label = policy.scale_action(np.asarray(expert.act(obs, info), dtype=np.float32).reshape(1, -1))
        obs_tensor = policy.flatten_obs(th.as_tensor(np.asarray(obs)[None], device=policy.device))
        with th.no_grad():
            if rng.random() < expert_probability:
                executed = th.as_tensor(label, dtype=th.float32, device=policy.device)
            else:
                executed = policy.act(obs_tensor, states)
                if action_noise_std > 0:
                    noise = rng.normal(0.0, action_noise_std, size=tuple(executed.shape))
                    executed = (executed + th.as_tensor(noise, dtype=executed.dtype, device=policy.device)
                                ).clamp(-1.0, 1.0)
            states = policy.advance(obs_tensor, executed, states)
        executed_np = executed.cpu().numpy().reshape(1, -1)
        obs, _, terminated, truncated, info = env.step(policy.unscale_action(executed_np)[0])
        observations.append(obs)
        actions.append(executed_np[0])
        labels.append(label[0])
    return RelabelledEpisode(np.asarray(observations, dtype=np.float32),
                             np.asarray(actions, dtype=np.float32).reshape(-1, action_dim),
                             np.asarray(labels, dtype=np.float32).reshape(-1, action_dim),
                             bool(info.get("is_success", False)) or bool(presearch),
                             None, dict(info))


def fit_actor(model, episodes: Sequence[RelabelledEpisode], gradient_steps: int, batch_size: int = 32,
              rng: np.random.Generator | None = None, learning_rate: float | None = None) -> float:
    """``gradient_steps`` supervised steps of the actor (and a copy into its target) on ``episodes``.

    Each step draws ``batch_size`` whole episodes uniformly, zero-pads them to the longest, runs the actor's
    memory over the executed (observation, action) history and regresses its output on the labels: the loss is
    the squared error averaged over the batch's real steps, weighted by the episodes' ``weights`` where they
    have them (a weighted mean, so its scale does not depend on the weights' scale).

    :param learning_rate: Adam's step size for the actor;
        default: the model's initial learning rate, ``lr_schedule(1)``, whatever a previous ``learn`` or
        the policy's ``actor_lr_scale`` left in the optimizer
    :return: mean loss over the last tenth of the steps (NaN for 0 steps)
    """
    if not episodes:
        raise ValueError("fit_actor needs at least one episode")
    if int(gradient_steps) != gradient_steps or gradient_steps < 0:
        raise ValueError(f"gradient_steps={gradient_steps!r} must be an integer >= 0")
    for k, episode in enumerate(episodes):
        steps = len(episode.actions)
        if steps < 1 or len(episode.observations) != steps + 1 or len(episode.labels) != steps:
            raise ValueError(f"episode {k}: needs T >= 1 actions and labels and T + 1 observations; got "
                             f"{steps} actions, {len(episode.labels)} labels, {len(episode.observations)} observations")
        if episode.weights is not None and (episode.weights.shape != (steps,) or not np.all(episode.weights >= 0)
                                            or not np.all(np.isfinite(episode.weights))):
            raise ValueError(f"episode {k}: weights must be {steps} finite numbers >= 0, one per step; got shape "
                             f"{episode.weights.shape}")
    rng = np.random.default_rng() if rng is None else rng
    device = model.device
    lengths = np.array([len(e.actions) for e in episodes])
    n, longest = len(episodes), int(lengths.max())
    obs_dim, action_dim = episodes[0].observations.shape[1], episodes[0].actions.shape[1]
    # One padded copy of the dataset, (n, L, ·): a batch is then a gather, not a Python loop.
    observations = np.zeros((n, longest, obs_dim), dtype=np.float32)
    actions = np.zeros((n, longest, action_dim), dtype=np.float32)
    labels = np.zeros((n, longest, action_dim), dtype=np.float32)
    weights = np.zeros((n, longest), dtype=np.float32)  # 0 on the padding: the mask and the weights in one
    for i, episode in enumerate(episodes):
        steps = lengths[i]
        observations[i, :steps] = episode.observations[:steps]
        actions[i, :steps] = episode.actions
        labels[i, :steps] = episode.labels
        weights[i, :steps] = 1.0 if episode.weights is None else episode.weights
    observations_t, actions_t, labels_t, weights_t = (th.as_tensor(a, device=device)
                                                      for a in (observations, actions, labels, weights))
    lengths_t = th.as_tensor(lengths, device=device)
    actor = model.actor
    learning_rate = float(model.lr_schedule(1.0) if learning_rate is None else learning_rate)
    for group in actor.optimizer.param_groups:
        group["lr"] = learning_rate
    model.policy.set_training_mode(True)
    losses = []
    for _ in range(int(gradient_steps)):
        index = th.as_tensor(rng.integers(0, n, size=batch_size), device=device)
        steps = int(lengths_t[index].max())
        obs = observations_t[index, :steps].transpose(0, 1)
        act = actions_t[index, :steps].transpose(0, 1)
        target = labels_t[index, :steps].transpose(0, 1)
        mask = (th.arange(steps, device=device)[:, None] < lengths_t[index][None, :]).float()
        weight = weights_t[index, :steps].transpose(0, 1)
        with model.precision.rnn():
            memory = actor.memory_sequence(obs, act)[:-1]
        pre_actions = actor.pre_activation(obs, memory)
        squared_error = ((th.tanh(pre_actions) - target) ** 2).sum(dim=-1)
        loss = (squared_error * weight).sum() / weight.sum().clamp_min(1e-8)
        if model.actor_regularization > 0:
            penalty = ((pre_actions**2).sum(dim=-1) * mask).sum() / mask.sum()
            loss = loss + model.actor_regularization * penalty
        model._step(actor.optimizer, actor, loss)
        model.precision.end_update()  # float16: the scaler must see each step's outcome, as in train()
        losses.append(loss.item())
    model.actor_target.load_state_dict(actor.state_dict())
    model.policy.set_training_mode(False)
    tail = losses[-max(1, len(losses) // 10):]
    return float(np.mean(tail)) if losses else float("nan")


@dataclass(frozen=True)
class DaggerSettings:
    """A DAgger schedule.

    :param iterations: rollout-and-fit rounds after the first (expert-only) round
    :param episodes: rollouts per round
    :param gradient_steps: actor steps per round, on the whole dataset so far
    :param batch_size: episodes per step
    :param expert_decay: the expert acts with probability ``expert_decay ** i`` in round i (round 0: 1,
        plain behaviour cloning; Ross et al. use beta_i = p^(i-1))
    """

    iterations: int = 6
    episodes: int = 200
    gradient_steps: int = 1000
    batch_size: int = 32
    expert_decay: float = 0.5

    def validate(self) -> None:
        for name in ("iterations", "episodes", "gradient_steps", "batch_size"):
            require_integer(f"DAgger {name}", getattr(self, name), 0 if name == "iterations" else 1, 10**6)
        if not (0.0 <= self.expert_decay <= 1.0):
            raise ValueError(f"DAgger expert_decay={self.expert_decay!r} must be in [0, 1]")


def dagger(model, expert, make_env: Callable[[], gym.Env], settings: DaggerSettings, seed: int,
           log: Callable[[dict[str, Any]], None] | None = None,
           reweight: Callable[[RelabelledEpisode], RelabelledEpisode] | None = None) -> list[RelabelledEpisode]:
    """Rounds 0 … ``settings.iterations`` of rollouts and fits on the aggregated dataset; returns the dataset.

    Round i's rollouts are reset with ``episode_seed(seed, DAGGER_ENV_INDEX + i, k)``. ``log`` receives, per
    round: round, expert_probability, episodes, success (share of the round's rollouts at the source;
    with probability 0 it is the agent's own success rate on the rollout distribution), dataset
    episodes and the fit's final loss (``diverged``: rollouts dropped because the plume diverged).
    ``reweight`` maps each rollout with steps to the episode added to the dataset
    (e.g. :func:`weight_tail` on the rollouts that ended in a failure), and the log then also counts the rollouts
    it changed (``reweighted``).
    """
    settings.validate()
    rng = np.random.default_rng(seed)
    env = make_env()
    dataset: list[RelabelledEpisode] = []
    try:
        for i in range(settings.iterations + 1):
            probability = settings.expert_decay**i if i else 1.0
            seeds = [episode_seed(seed, DAGGER_ENV_INDEX + i, k) for k in range(settings.episodes)]
            rollouts = rollout_relabelled(model, expert, env, seeds, probability, rng)
            acted = [r for r in rollouts if len(r.actions)]  # trials a pre-search ended have no steps
            added = acted if reweight is None else [reweight(r) for r in acted]
            dataset.extend(added)
            # Nothing to fit while every trial so far ended in its pre-search (short time limits).
            loss = fit_actor(model, dataset, settings.gradient_steps, settings.batch_size, rng) if dataset \
                else float("nan")
            if log is not None:
                log({"round": i, "expert_probability": probability, "episodes": len(rollouts),
                     "diverged": settings.episodes - len(rollouts),
                     "success": float(np.mean([r.success for r in rollouts])), "dataset_episodes": len(dataset),
                     "loss": loss, **({} if reweight is None else
                                      {"reweighted": sum(a is not r for a, r in zip(added, acted, strict=True))})})
    finally:
        env.close()
    return dataset
