"""Hand-coded navigators: each finds a laminar plume's source, and their inner models behave."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sb3_plume.envs import PlumeTrackingEnv
from sb3_plume.experiments.evaluation import EvaluationConfig, run_trial
from sb3_plume.experiments.policies import NavigatorPolicy, build_navigator
from sb3_plume.navigators import (
    BayesianNavigator,
    InfotaxisNavigator,
    MothNavigator,
    SourceMap,
    SurgeCastNavigator,
    ZigzagNavigator,
    wrap_angle,
)
from sb3_plume.navigators.bayesian import value_iteration


def laminar_env(**kwargs) -> PlumeTrackingEnv:
    return PlumeTrackingEnv(zeta=1.0, max_episode_seconds=300.0, zigzag_presearch=False, **kwargs)


@pytest.mark.parametrize("method", ["moth", "surge-cast", "bayesian", "infotaxis"])
def test_finds_source_in_laminar_plume(method):
    config = EvaluationConfig(episodes=1, zeta=1.0, start=(60.0, -20.0), max_seconds=300.0, keep_trajectories=False)
    env = laminar_env()
    record = run_trial(env, NavigatorPolicy(build_navigator(method)), config, index=0, seed=3)
    assert record.success, record


def _state(obj) -> dict:
    """An object's attributes, nested navigators expanded, arrays as lists: what reset has to restore."""
    out = {}
    for key, value in vars(obj).items():
        if hasattr(value, "__dict__") and not callable(value):
            out[key] = _state(value)
        else:
            out[key] = value.tolist() if isinstance(value, np.ndarray) else value
    return out


@pytest.mark.parametrize("method", ["zigzag", "moth", "surge-cast", "bayesian", "infotaxis"])
def test_reset_leaves_no_state_of_the_trial_before(method):
    """After a trial that surged to the upwind wall and cast, reset gives the state of a navigator that never ran:
    a trial's outcome depends on its seed only, not on the trials its evaluation worker ran before (surge-cast kept
    its cast side, and one compass trial came out differently with one and with two workers)."""
    tuned = {"wall_margin": 6, "lost_time": 3, "overshoot_cast": 0.35, "first_cast_upwind": 0.5, "max_casts": 8}
    kwargs = tuned if method == "surge-cast" else {}
    config = EvaluationConfig(episodes=1, zeta=1.0, start=(60.0, -20.0), source=(8.0, 0.0), max_seconds=120.0,
                              keep_trajectories=False)
    used = NavigatorPolicy(build_navigator(method, **kwargs))
    run_trial(laminar_env(), used, config, index=0, seed=3)
    env = laminar_env()
    obs, info = env.reset(seed=4, options={"start": (30.0, 10.0)})
    fresh = NavigatorPolicy(build_navigator(method, **kwargs))
    used.reset(obs, info)
    fresh.reset(obs, info)
    assert _state(used.navigator) == _state(fresh.navigator)


def test_navigators_never_read_the_source():
    info = {"position": np.array([60.0, -20.0]), "heading": 0.0, "wind": np.array([1.0, 0.0]),
            "concentration": 0.0, "detected": True, "time": 0.0, "time_since_detection": 0.0,
            "presearch_seconds": 0.0}
    for method in ("moth", "surge-cast", "bayesian", "infotaxis", "zigzag"):
        nav = build_navigator(method)
        nav.reset(info)  # a KeyError here would mean the navigator reads what a robot cannot sense
        assert np.isfinite(nav.action(dict(info, time=1.0))).all()


def test_zigzag_stays_inside_the_area():
    env = PlumeTrackingEnv(zeta=2.0, max_episode_seconds=3000.0, zigzag_presearch=False, threshold=1e12)
    nav = ZigzagNavigator()
    _, info = env.reset(seed=0, options={"start": (50.0, 0.0), "source": (20.0, 0.0)})
    nav.reset(info)
    for _ in range(1500):
        _, _, terminated, truncated, info = env.step(nav.action(info))
        x, y = info["position"]
        assert 0.0 <= x <= 100.0 and -50.0 <= y <= 50.0
        assert not terminated or info["is_success"]
        if terminated:
            break


def test_moth_turns_to_track_in_then_track_out():
    nav = MothNavigator()
    base = {"position": np.array([50.0, 0.0]), "heading": math.pi / 2, "wind": np.array([1.0, 0.0]),
            "time": 10.0, "time_since_detection": math.inf, "detected": False}
    nav.reset(base)
    # Upwind is -x; heading +y is clockwise of upflow (pi), so the offset side is -1.
    psi = nav.heading(dict(base, detected=True, time_since_detection=0.0))
    assert nav.mode.value == "track_in"
    assert math.isclose(wrap_angle(psi), wrap_angle(math.pi - math.radians(30.0)))
    nav.heading(dict(base, time=13.0, time_since_detection=3.0, position=np.array([47.0, 0.0])))
    assert nav.mode.value == "track_out"
    assert len(nav.memory) == 1
    for k in range(10):
        nav._remember(np.array([float(k), 0.0]))
    assert len(nav.memory) == nav.max_memory  # the cap on remembered detection points


def test_moth_waypoint_timeout_falls_back_to_find():
    nav = MothNavigator()
    info = {"position": np.array([50.0, 0.0]), "heading": 0.0, "wind": np.array([1.0, 0.0]), "time": 0.0,
            "time_since_detection": 0.0, "detected": True}
    nav.reset(info)
    nav.heading(info)
    # Never reaches any waypoint: each one times out after 15 s; with one remembered point, track-out plus
    # a 4-vertex bowtie end in FIND after at most 5 * 15 s.
    for t in range(3, 3 + 5 * 15 + 2):
        nav.heading(dict(info, detected=False, time=float(t), time_since_detection=float(t)))
    assert nav.mode.value == "find"


def test_bayesian_posterior_normalised_and_upwind():
    source_map = SourceMap()
    wind = np.array([1.0, 0.0])
    robot = np.array([60.0, 0.0])
    for k in range(60):
        source_map.update(robot, k % 5 == 0, wind)
        assert math.isclose(source_map.posterior().sum(), 1.0, rel_tol=1e-9)
    b = source_map.posterior()
    x = source_map.xc
    # With the wind blowing toward +x, the mass lies upwind (smaller x) of the detections.
    assert b[x < robot[0]].sum() > 0.8 > 0.05 > b[x > robot[0] + 5.0].sum()
    assert source_map.most_probable()[0] < robot[0]


def test_infotaxis_entropy_decreases_on_average():
    env = laminar_env()
    nav = InfotaxisNavigator(zigzag_until_detection=False)
    _, info = env.reset(seed=1, options={"start": (50.0, 5.0), "source": (20.0, 0.0)})
    nav.reset(info)
    entropies = [nav.entropy()]
    for _ in range(40):
        _, _, terminated, _, info = env.step(nav.action(info))
        entropies.append(nav.entropy())
        if terminated:
            break
    assert np.mean(np.diff(entropies)) < 0
    assert entropies[-1] < entropies[0]


def test_value_iteration_is_the_fixed_point_of_the_8_neighbour_bellman_equation():
    rng = np.random.default_rng(0)
    reward = rng.random((7, 5)) ** 4
    values = value_iteration(reward, 0.9, tol=1e-12)
    # Brute force: the best of the up-to-8 neighbours of every cell, itself excluded.
    best = np.array([[max(values[j, k] for j in range(max(i - 1, 0), min(i + 2, 7))
                          for k in range(max(m - 1, 0), min(m + 2, 5)) if (j, k) != (i, m))
                      for m in range(5)] for i in range(7)])
    np.testing.assert_allclose(values, reward + 0.9 * best, rtol=1e-9)


@pytest.mark.parametrize("planner, west", [("argmax", False), ("value_iteration", True)])
def test_value_iteration_heads_for_near_mass_not_the_far_argmax(planner, west):
    # With 8 neighbours a diagonal move costs as much as a straight one, so the three cells west of the
    # robot tie: "west" means any heading with a westward component.
    # Without a padded wind history the first update has no wind to work with and leaves the map as it is.
    nav = BayesianNavigator(planner=planner, pad_history=False)
    info = {"position": np.array([51.25, 0.0]), "heading": 0.0, "wind": np.array([1.0, 0.0]),
            "detected": False, "time": 0.0, "time_since_detection": math.inf}
    nav.reset(info)
    nav.detected_once = True
    # Robot in cell (20, 12). Two cells of 0.3 four cells west, one of 0.4 (the argmax) 18 cells east.
    b = np.full(nav.map.shape, 1e-12)
    b[15, 12] = b[16, 12] = 0.3
    b[38, 12] = 0.4
    nav.map.log_b = np.log(b / b.sum())
    psi = nav.heading(info)
    if west:
        assert math.cos(psi) < -0.5
    else:
        assert math.cos(psi) > 0.99  # straight for the far cell


def test_padded_history_keeps_far_upwind_sources_after_an_early_detection():
    wind, robot = np.array([1.0, 0.0]), np.array([80.0, 0.0])
    far_mass = {}
    for pad in (False, True):
        source_map = SourceMap(pad_history=pad)
        for _ in range(5):
            source_map.update(robot, False, wind)
        source_map.update(robot, True, wind)
        far_mass[pad] = source_map.posterior()[source_map.xc < 40.0].sum()
    # 5 s of measured wind cannot carry odour 40 m: without the padding such sources are ruled out, although
    # the source has been emitting since before the robot started.
    assert far_mass[False] < 1e-9
    assert far_mass[True] > 0.3


def _sensing(position, time, detected, since):
    return {"position": np.array(position, dtype=float), "heading": 0.0, "wind": np.array([1.0, 0.0]),
            "concentration": 0.0, "detected": detected, "time": float(time), "time_since_detection": float(since)}


def test_surge_cast_wall_margin_turns_casts_and_surges_back_into_the_area():
    # Plume lost 3 s ago near the crosswind wall y = -50: with the wind along +x the first cast leg (side +1)
    # heads toward -y.
    spec, walled = SurgeCastNavigator(), SurgeCastNavigator(wall_margin=6.0)
    for nav in (spec, walled):
        nav.reset(_sensing((50.0, -47.0), 0.0, True, 0.0))
        nav.heading(_sensing((50.0, -47.0), 0.0, True, 0.0))
    spec_heading = spec.heading(_sensing((50.0, -47.0), 3.0, False, 3.0))
    walled_heading = walled.heading(_sensing((50.0, -47.0), 3.0, False, 3.0))
    assert math.sin(spec_heading) < -0.9   # the spec's cast runs into the wall
    assert math.sin(walled_heading) > 0.9  # the walled one casts the other way
    # Surging with odour at the upwind wall x = 0: upwind would leave the area, so it casts across the wind.
    for nav, upwind_expected in ((SurgeCastNavigator(), True), (SurgeCastNavigator(wall_margin=6.0), False)):
        nav.reset(_sensing((3.0, 0.0), 0.0, True, 0.0))
        psi = nav.heading(_sensing((3.0, 0.0), 0.0, True, 0.0))
        assert (math.cos(psi) < -0.99) == upwind_expected
        if not upwind_expected:
            assert abs(math.sin(psi)) > 0.9


def test_surge_cast_overshoot_cast_leans_downwind_after_losing_the_plume_at_the_upwind_wall():
    # Wind along +x: upwind is -x and the upwind wall is x = 0. A robot that loses the plume 4 m from it has
    # passed the source, so the overshoot navigator's casts lean downwind (+x); elsewhere they lean upwind.
    def lost_heading(nav, position, t=3.0):
        nav.reset(_sensing(position, 0.0, True, 0.0))
        nav.heading(_sensing(position, 0.0, True, 0.0))
        return nav.heading(_sensing(position, t, False, t))

    walled = dict(wall_margin=6.0)
    assert math.cos(lost_heading(SurgeCastNavigator(**walled), (4.0, 0.0))) < 0  # leans upwind, into the wall
    overshoot = SurgeCastNavigator(**walled, overshoot_cast=math.radians(20))
    psi = lost_heading(overshoot, (4.0, 0.0))
    assert math.cos(psi) == pytest.approx(math.sin(math.radians(20)))  # 20 degrees downwind of crosswind
    assert math.cos(lost_heading(overshoot, (50.0, 0.0))) < 0           # lost mid-area: the usual upwind lean
    # Without a reset: overshot at the wall, the lean stays downwind away from it until the next detection ends it.
    lost_heading(overshoot, (4.0, 0.0))
    assert math.cos(overshoot.heading(_sensing((12.0, 0.0), 3.5, False, 3.5))) > 0
    overshoot.heading(_sensing((12.0, 0.0), 4.0, True, 0.0))
    assert math.cos(overshoot.heading(_sensing((12.0, 0.0), 7.5, False, 3.5))) < 0
    # And a reset (a new episode) ends it.
    lost_heading(overshoot, (4.0, 0.0))
    overshoot.reset(_sensing((50.0, 0.0), 0.0, False, 0.0))
    overshoot.tracking = True  # lost mid-area in the new episode, as after a first detection
    assert math.cos(overshoot.heading(_sensing((50.0, 0.0), 3.0, False, 3.0))) < 0
    # Near the downwind wall both downwind-leaning sides lead out: it leans upwind again (the side is corrected
    # at the next step's wall check, as for any cast leg).
    lost_heading(overshoot, (4.0, 0.0))
    assert math.cos(overshoot.heading(_sensing((98.0, -47.0), 5.0, False, 5.0))) < 0
    psi = overshoot.heading(_sensing((97.0, -46.0), 6.0, False, 6.0))
    assert math.cos(psi) < 0 and math.sin(psi) > 0  # upwind-leaning, away from the wall y = -50


def test_surge_cast_first_cast_upwind_leans_only_the_first_leg_after_a_loss():
    # Wind along +x (upwind -x). Lost 3 s after the last detection mid-area, the first leg leans 46 degrees
    # upwind instead of 10; the second leg (after first_cast = 4 s) and later ones lean the usual 10 degrees.
    def lost(nav, position=(50.0, 0.0)):
        nav.reset(_sensing(position, 0.0, True, 0.0))
        nav.heading(_sensing(position, 0.0, True, 0.0))
        return nav.heading(_sensing(position, 3.0, False, 3.0))

    lean = 0.8
    nav = SurgeCastNavigator(wall_margin=6.0, first_cast_upwind=lean)
    psi = lost(nav)
    assert -math.cos(psi) == pytest.approx(math.sin(lean))  # upwind component of the first leg
    second = nav.heading(_sensing((50.0, 0.0), 7.5, False, 7.5))
    assert -math.cos(second) == pytest.approx(math.sin(nav.cast_upwind))
    assert math.sin(second) * math.sin(psi) < 0  # the other side
    # A new loss after a detection starts a new first leg.
    nav.heading(_sensing((50.0, 0.0), 8.0, True, 0.0))
    assert -math.cos(nav.heading(_sensing((50.0, 0.0), 11.5, False, 3.5))) == pytest.approx(math.sin(lean))
    # Without the option every leg leans cast_upwind (the spec's navigator, unchanged).
    assert -math.cos(lost(SurgeCastNavigator())) == pytest.approx(math.sin(math.radians(10)))
    # Near the upwind wall the steep first leg would leave the area: it falls back to the usual lean.
    psi = lost(SurgeCastNavigator(wall_margin=6.0, first_cast_upwind=lean), (3.0, 0.0))
    assert -math.cos(psi) == pytest.approx(math.sin(math.radians(10)))


def test_surge_cast_wall_turn_turns_off_a_wall_the_same_way_whatever_the_cast_wants():
    # Heading out through y = -50 at 3 m from it, 30 degrees east of straight south: the nearer direction along
    # the wall is east; it heads 10 degrees north of east, a 70-degree counter-clockwise turn (the env's action
    # -70/90), whatever the cast wanted.
    def step(nav, position, heading, time, detected=False, since=5.0):
        info = {**_sensing(position, time, detected, since), "heading": heading}
        return float(nav.action(info)[0])

    south_east = -math.pi / 2 + math.radians(30)
    for lost_for in (3.5, 5.0, 9.0, 30.0):  # whatever the cast leg and side
        nav = SurgeCastNavigator(wall_margin=6.0, wall_turn=6.0)
        nav.reset(_sensing((40.0, -47.0), 0.0, True, 0.0))
        nav.heading(_sensing((40.0, -47.0), 0.0, True, 0.0))
        assert step(nav, (40.0, -47.0), south_east, lost_for, since=lost_for) == pytest.approx(-70 / 90)
    # Mirrored (30 degrees west of south): clockwise.
    nav = SurgeCastNavigator(wall_margin=6.0, wall_turn=6.0)
    nav.reset(_sensing((40.0, -47.0), 0.0, True, 0.0))
    nav.heading(_sensing((40.0, -47.0), 0.0, True, 0.0))
    assert step(nav, (40.0, -47.0), -math.pi / 2 - math.radians(30), 4.0) == pytest.approx(70 / 90)
    # Straight at the upwind wall x = 0 from y = 20: toward the area's centre (y = 0), i.e. counter-clockwise,
    # a full quarter turn (100 degrees are needed).
    assert step(nav, (2.0, 20.0), math.pi, 6.0) == -1.0
    # Heading along or away from the wall, or farther than wall_margin: the plain navigator's action.
    for position, heading in (((40.0, -47.0), 0.0), ((40.0, -47.0), math.pi / 2), ((40.0, -40.0), -math.pi / 2)):
        plain, turning = SurgeCastNavigator(wall_margin=6.0), SurgeCastNavigator(wall_margin=6.0, wall_turn=6.0)
        for navigator in (plain, turning):
            navigator.reset(_sensing(position, 0.0, True, 0.0))
            navigator.heading(_sensing(position, 0.0, True, 0.0))
        assert step(plain, position, heading, 4.0) == step(turning, position, heading, 4.0)
    # While surging (odour within lost_time) the plume leads: no turn off the wall.
    plain, turning = SurgeCastNavigator(wall_margin=6.0), SurgeCastNavigator(wall_margin=6.0, wall_turn=6.0)
    for navigator in (plain, turning):
        navigator.reset(_sensing((40.0, -47.0), 0.0, True, 0.0))
    assert step(plain, (40.0, -47.0), south_east, 1.0, True, 0.0) == \
        step(turning, (40.0, -47.0), south_east, 1.0, True, 0.0)
    for bad in (True, 0.0, 50.0):
        with pytest.raises(ValueError, match=r"wall_turn=.* m must be None or lie in \(0, 50\)"):
            SurgeCastNavigator(wall_margin=6.0, wall_turn=bad)


def test_surge_cast_first_cast_upwind_is_checked():
    with pytest.raises(ValueError, match=r"first_cast_upwind=1.6 rad must be None or lie in \[0, 1.5708\)"):
        SurgeCastNavigator(first_cast_upwind=1.6)
    with pytest.raises(ValueError, match="first_cast_upwind=True rad"):
        SurgeCastNavigator(first_cast_upwind=True)


def test_surge_cast_overshoot_cast_is_checked():
    with pytest.raises(ValueError, match="overshoot_cast needs a wall_margin"):
        SurgeCastNavigator(overshoot_cast=0.3)
    with pytest.raises(ValueError, match=r"overshoot_cast=2.0 rad must be None or lie in \(0, 1.5708\)"):
        SurgeCastNavigator(wall_margin=6.0, overshoot_cast=2.0)
    with pytest.raises(ValueError, match="overshoot_cast=True must be None or an angle in rad, not a bool"):
        SurgeCastNavigator(wall_margin=6.0, overshoot_cast=True)


def test_surge_cast_wall_margin_is_checked():
    with pytest.raises(ValueError, match="wall_margin=60.0 m must be None or lie in"):
        SurgeCastNavigator(wall_margin=60.0)
