"""Options of the ``flexwing`` command that shape what it computes, and the bound on the boxes of
every lattice an aircraft model makes.

* ``modes --n-wing-modes`` sets the interior modes per wing of the free aircraft's CMS model:
  its free-free frequencies converge from above to the unreduced model's as the count grows
  (Craig-Bampton, a Rayleigh-Ritz reduction); a cantilever refuses it (test_cli_bad_inputs).
* ``--option -1e9`` of an option taking one value is that value, as ``--option=-1e9`` is.
* a lattice of more than MAX_BOXES boxes is refused where it is made: a model's planforms
  (ModelError naming the model file, its lifting span and the allowed span) and the doublet
  lattice of any lattice (ValueError).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from simulator.aero.aircraft_planforms import LatticeDensity, model_lattice
from simulator.aero.dlm import prepare_doublet_lattice
from simulator.aero.lattice import MAX_BOXES
from simulator.aero.planform import Planform, build_lattice
from simulator.cli import build_parser, main
from simulator.failures import UsageError
from simulator.model.toml_io import ModelError, load_model

from .test_cli_bad_inputs import enlarged


def _modes(capsys, *options: str) -> dict:
    assert main(["modes", "--json", "--n-free", "10", *options]) == 0
    return json.loads(capsys.readouterr().out)


def test_n_wing_modes_sets_the_cms_model(capsys):
    few = _modes(capsys, "--n-wing-modes", "2")
    default = _modes(capsys)
    many = _modes(capsys, "--n-wing-modes", "30")
    assert default == _modes(capsys, "--n-wing-modes", "10")
    fe = np.array(default["free_free_hz"][6:])  # the elastic modes; the unreduced model's
    for r in (few, many):
        assert r["free_free_hz"] == default["free_free_hz"]  # unreduced: not the option's
        assert r["clamped_wing_hz"] == default["clamped_wing_hz"]  # --n-clamped's
    errors = [np.array(r["cms_free_free_hz"][6:]) - fe for r in (few, default, many)]
    assert np.all(errors[0] > -1e-6) and np.all(errors[1] > -1e-6) and np.all(errors[2] > -1e-6)
    assert errors[0].max() > 10 * errors[2].max()  # 2 modes per wing: far above; 30: close
    assert np.all(errors[2] <= errors[1] + 1e-6) and np.all(errors[1] <= errors[0] + 1e-6)


@pytest.mark.parametrize("argv, dest, value", [
    (["stability", "--altitude", "-1e9"], "altitude", -1e9),
    (["stability", "--altitude=-250"], "altitude", -250.0),
    (["stability", "--altitude", "-.5"], "altitude", -0.5),
    (["stability", "--speeds", "-1", "60", "5"], "speeds", [-1.0, 60.0, 5.0]),
    (["stability", "--speeds", "-1e3", "-inf", "5", "--altitude", "-2"], "speeds", [-1e3, -np.inf, 5.0]),
    (["run", "--out", "-1e3"], "out", "-1e3"),
    (["stability", "--json", "-inf", "--altitude", "-INF"], "json", "-inf"),
    (["modes", "--n-free", "-3"], None, None),  # refused by its range, as a value
])
def test_negative_values_of_options(argv, dest, value):
    parser = build_parser()
    if dest is None:
        with pytest.raises(UsageError, match="must be an integer >= 1, got -3"):
            parser.parse_args(argv)
        return
    args = parser.parse_args(argv)
    assert getattr(args, dest) == value
    if "-INF" in argv:
        assert args.altitude == -np.inf


def test_a_model_lattice_over_the_bound_is_refused_where_it_is_made(tmp_path):
    (tmp_path / "m.toml").write_text(enlarged(4.0))
    model = load_model(str(tmp_path / "m.toml"))
    assert model_lattice(model, LatticeDensity(10.0, 6)).n == 1152
    with pytest.raises(ModelError, match=r"m.toml: components: the 19.2 m lifting span makes 3072 boxes of a lattice "
                                         r"\(20 boxes per metre x 8 chordwise\); at most 3000 .* a lifting span up to "
                                         r"about 18.8 m"):
        model_lattice(model)


def test_the_doublet_lattice_refuses_more_boxes_than_the_bound():
    wide = Planform(np.array([[0.0, 0.0, 0.0], [0.0, 10.0, 0.0]]), [1.0, 1.0], n_span=MAX_BOXES + 1, n_chord=1)
    with pytest.raises(ValueError, match=f"at most {MAX_BOXES} boxes .*, got {MAX_BOXES + 1}"):
        prepare_doublet_lattice(build_lattice([wide]))
