"""The compass protocol (``sb3_plume validate --compass``) at a tiny budget: its three outputs, the same trials for
every method, and paired intervals on those trials."""

import json

import pytest

from sb3_plume.cli.main import main
from sb3_plume.experiments.aggregate import paired_difference
from sb3_plume.experiments.compass import COMPASS_DIRECTIONS, COMPASS_ZETAS, CompassProtocol, check_same_trials

TUNED = '{"wall_margin": 6, "lost_time": 3, "overshoot_cast": 0.35, "first_cast_upwind": 0.5, "max_casts": 8}'


def compass(out, *extra):
    code = main(["validate", "--compass", "pretrained:rtd3_plume", TUNED, "--method", "rtd3", "--method",
                 "surge-cast", "--episodes", "2", "--workers", "1", "--out", str(out), *extra])
    assert code == 0
    return json.loads(out.with_suffix(".json").read_text())


def test_a_tiny_compass_run_writes_table_record_and_plot_on_the_same_trials(tmp_path):
    record = compass(tmp_path / "compass.md", "--wind-angles", "0", "135")
    assert (tmp_path / "compass.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (tmp_path / "compass.md").read_text()
    assert "![success against wind direction](compass.png)" in report and "| 0° | 135° | total |" in report
    model, navigator = record["models"]
    assert [m["method"] for m in record["models"]] == ["rtd3", "surge-cast"]
    assert list(model["cells"]) == [f"zeta = {z:g}" for z in COMPASS_ZETAS] + [
        f"zeta = {z:g}, wind +135 deg" for z in COMPASS_ZETAS]
    # The learned agent (with the env's pre-search) and the navigator (without) met the same starts and sources,
    # and every cell has trials of its own.
    for name, cell in model["cells"].items():
        assert cell["starts"] == navigator["cells"][name]["starts"]
        assert cell["sources"] == navigator["cells"][name]["sources"]
    assert len({str(c["sources"]) for c in model["cells"].values()}) == 6
    # The paired interval is the bootstrap over those trials, the model minus the navigator.
    (comparison,) = record["comparisons"]
    first = [o for c in model["cells"].values() for o in c["outcomes"]]
    other = [o for c in navigator["cells"].values() for o in c["outcomes"]]
    assert comparison["total"] == pytest.approx(list(paired_difference(first, other)))
    along_135 = [o for name, c in model["cells"].items() if "135" in name for o in c["outcomes"]]
    other_135 = [o for name, c in navigator["cells"].items() if "135" in name for o in c["outcomes"]]
    assert comparison["per_direction"]["135"] == pytest.approx(list(paired_difference(along_135, other_135)))
    assert record["protocol"]["cell_seeds"]["zeta = 5, wind +135 deg"] == 40_000 + 1_350_000 + 50

    # One cell run alone meets that cell's trials of the larger run.
    alone = compass(tmp_path / "alone.md", "--wind-angles", "135", "--zetas", "5")
    cell = alone["models"][1]["cells"]["zeta = 5, wind +135 deg"]
    assert cell["sources"] == navigator["cells"]["zeta = 5, wind +135 deg"]["sources"]
    assert cell["outcomes"] == navigator["cells"]["zeta = 5, wind +135 deg"]["outcomes"]

    changed = json.loads(json.dumps(record["models"]))
    changed[1]["cells"]["zeta = 2"]["sources"][0] = [1.0, 1.0]
    with pytest.raises(ValueError, match="met different trials in zeta = 2"):
        check_same_trials(changed)


def test_the_full_protocol_and_bad_compass_arguments(tmp_path, capsys):
    protocol = CompassProtocol()
    assert protocol.zetas == (2.0, 5.0, 6.0) and protocol.episodes == 100 and len(protocol.cells()) == 24
    assert protocol.wind_angles == COMPASS_DIRECTIONS == (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
    with pytest.raises(ValueError, match="direction 360.0 deg is outside the accepted range \\[0, 360\\)"):
        CompassProtocol(wind_angles=(360.0,))
    assert main(["validate", "{}", "{}", "--method", "surge-cast", "--method", "zigzag", "--episodes", "1"]) == 2
    assert "one method per model needs --compass" in capsys.readouterr().err
    assert main(["validate", "--compass", "{}", "--method", "surge-cast", "--method", "zigzag",
                 "--method", "infotaxis", "--out", str(tmp_path / "x.md")]) == 2
    assert "--method given 3 times for 1 models" in capsys.readouterr().err
