"""Scenario files: what a ``flexwing stability`` study runs (model, flight condition, speeds,
cases, lattice; or the preloads of a cantilever wing's flutter study) and the time-domain runs
of ``flexwing run`` (:mod:`simulator.scenario.time_io`), read and validated like the model files
(:mod:`simulator.scenario.toml_io`)."""

from .toml_io import (PreloadScenario, Scenario, ScenarioError, check_preload_model, is_model_file, load_scenario,
                      parse_scenario)

__all__ = ["PreloadScenario", "Scenario", "ScenarioError", "check_preload_model", "is_model_file", "load_scenario",
           "parse_scenario"]
