"""The shipped agents: listed, loaded without unpickling, and run through the evaluation protocol."""

import json

import numpy as np
import pytest

from sb3_plume import pretrained
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec


def test_at_least_one_agent_is_shipped_with_its_manifest_and_readme():
    names = pretrained.available()
    assert names
    for name in names:
        folder = pretrained.path(name)
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["env_id"] == "sb3_plume/PlumeTracking-v0"
        assert (folder / "README.md").read_text().strip()


#: The method that loads each shipped agent in the evaluation.
METHOD_OF = pretrained.AGENT_METHODS


def test_every_shipped_agent_has_a_method():
    assert set(METHOD_OF) == set(pretrained.available())
    # Each default agent is loaded by the method it is the default of.
    assert all(METHOD_OF[name] == method for method, name in pretrained.DEFAULT_AGENTS.items())


def test_rtd3_is_end_to_end_rl_and_rtd3_residual_the_correction_of_surge_cast():
    """The method name chooses the default agent and the table label; the paper's rows belong to rtd3 alone."""
    from sb3_plume.envs.wrappers.stack import wrapper_names
    from sb3_plume.experiments.tables import METHOD_NAMES, PAPER_TABLES

    assert pretrained.default_for("rtd3") == "pretrained:rtd3_wind_frame_plume"
    assert pretrained.default_for("rtd3-residual") == "pretrained:rtd3_residual_plume"
    assert METHOD_NAMES["rtd3"] == "Recurrent TD3"
    assert "RL residual on surge-cast" in METHOD_NAMES["rtd3-residual"]
    assert all("rtd3" in paper and "rtd3-residual" not in paper for paper in PAPER_TABLES.values())
    stacks = {name: wrapper_names(json.loads((pretrained.path(name) / "manifest.json").read_text())["env_wrapper"])
              for name in ("rtd3_plume", "rtd3_wind_frame_plume", "rtd3_residual_plume")}
    assert "ResidualControl" not in stacks["rtd3_plume"] and "ResidualControl" in stacks["rtd3_residual_plume"]
    # The default end-to-end agent observes in the wind's frame and acts with no navigator, from the start.
    assert stacks["rtd3_wind_frame_plume"] == ["WindFrameObservation"]


@pytest.mark.parametrize("name", pretrained.available())
def test_shipped_agent_acts_the_same_loaded_directly_and_through_the_evaluation(name):
    """Twenty seeded observations: ``pretrained.load`` threading its own hidden state gives exactly the actions the
    evaluation's adapter gives; a recurrent agent's actions depend on that state (reset each step, they differ)."""
    policy = pretrained.load(name)
    adapter = PolicySpec(METHOD_OF[name], model_path=f"pretrained:{name}").build()
    rng = np.random.default_rng(0)
    observations = rng.uniform(0.0, 1.0, (20, *policy.observation_space.shape)).astype(np.float32)
    direct, memoryless, state = [], [], None
    adapter.reset(observations[0], {})
    through_evaluation = []
    for k, obs in enumerate(observations):
        action, state = policy.predict(obs[None], state=state, episode_start=np.array([k == 0]), deterministic=True)
        direct.append(float(action[0, 0]))
        fresh, _ = policy.predict(obs[None], state=None, episode_start=np.array([True]), deterministic=True)
        memoryless.append(float(fresh[0, 0]))
        through_evaluation.append(float(adapter.act(obs, {})[0]))
    assert direct == through_evaluation
    if name != "td3_plume":  # TD3 has no memory: each action is the observation's alone
        assert direct[1:] != memoryless[1:]
    else:
        assert direct == memoryless


@pytest.mark.parametrize("name", pretrained.available())
def test_shipped_agent_finds_the_source_on_the_first_table_trials(name):
    """Every shipped agent finds the source in at least three of Table trials 0-3 (trial seed 1, zeta 2, 400 s);
    results/agent_trials_before.json records four for each but rtd3_wind_frame_plume, which searches from the Table's
    start itself and times out in trial 1 (the exact trials: tests/test_shipped_agents_regression.py)."""
    config = EvaluationConfig(episodes=4, zeta=2.0, seed=1, workers=1, progress=False, keep_trajectories=False)
    result = evaluate(PolicySpec(METHOD_OF[name], model_path=f"pretrained:{name}"), config)
    assert result.successes >= 3, [t.outcome for t in result.trials]


def test_every_shipped_readme_says_how_the_agent_was_trained():
    """Imitation is never passed off as RL: each README names its training method in its first paragraph."""
    for name in pretrained.available():
        intro = (pretrained.path(name) / "README.md").read_text().split("\n\n")[1]
        if "dagger" in name:
            assert "DAgger" in intro and "no RL" in intro, name
        else:
            assert "trained by RL" in intro, name


def test_unknown_agent_names_the_available_ones():
    with pytest.raises(ValueError, match="no pretrained agent 'nope'; available"):
        pretrained.path("nope")
    assert pretrained.resolve("some/file.zip") == "some/file.zip"


def test_sb3_td3_exports_weights_only_and_acts_the_same(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import TD3

    from sb3_plume.experiments.policies import load_model
    from sb3_plume.recurrent_td3 import export_policy, load_exported_policy

    model = TD3("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs=dict(net_arch=[16, 16]), learning_starts=10, seed=0)
    model.learn(40)
    folder = export_policy(model, tmp_path / "td3")
    policy = load_exported_policy(folder)
    obs = np.random.default_rng(0).uniform(-1, 1, (8, 3)).astype(np.float32)
    np.testing.assert_allclose(policy.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0],
                               rtol=1e-6)
    assert type(load_model("td3", str(folder))).__name__ == "TD3Policy"  # evaluate --method td3 --model DIR


def test_every_default_agent_ships_and_loads_as_its_method():
    from sb3_plume.experiments.policies import load_model

    for method, name in pretrained.DEFAULT_AGENTS.items():
        assert pretrained.default_for(method) == f"pretrained:{name}"
        policy = load_model(method, pretrained.resolve(f"pretrained:{name}"))
        expected = "TD3Policy" if method == "td3" else "RecurrentTD3Policy"
        assert type(policy).__name__ == expected
