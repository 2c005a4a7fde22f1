"""`flexwing onset`: its failures (one line on stderr, exit 2 for bad input, nothing written)
and, marked slow, the full run's JSON (the keys of the issue's contract) and plots.

References: the command-line conventions of simulator/cli.py's module docstring; the JSON
contract of the divergence-onset tests (issue, step 5)."""

import json
from pathlib import Path

import pytest

from simulator.cli import main

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("argv, says", [
    (["onset", str(REPO / "scenarios" / "goland_preload.toml")], "preload scenario"),
    (["onset", str(REPO / "simulator" / "model" / "data" / "goland_wing.toml")], "cantilever wing"),
    (["onset", "--json", "/dev/null/onset.json"], "--json: the folder /dev/null cannot be created"),
    (["onset", "--plots", " "], "--plots: the plot folder must be named"),
    (["onset", "no_such_scenario.toml"], "no_such_scenario.toml"),
])
def test_bad_input_is_one_line_and_exit_2(argv, says, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("flexwing: error:") and says in err and "\n" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_full_run_writes_the_contract_and_the_plots(tmp_path, capsys):
    target, plots = tmp_path / "onset.json", tmp_path / "plots"
    assert main(["onset", "--json", str(target), "--plots", str(plots)]) == 0
    result = json.loads(target.read_text())
    assert set(result["cases"]) == {"linear_integrated", "nonlinear_integrated"}
    for case in result["cases"].values():
        assert {"eigen_m_s", "time_domain_m_s", "rel_diff", "freq_rel_diff", "above_onset"} <= set(case)
        assert case["above_onset"] in ("divergence", "limit cycle")
        assert abs(case["rel_diff"]) < 0.02 and abs(case["freq_rel_diff"]) < 0.03
    assert sorted(p.name for p in plots.iterdir()) == ["above_onset_linear_integrated.png",
                                                       "above_onset_nonlinear_integrated.png"]
