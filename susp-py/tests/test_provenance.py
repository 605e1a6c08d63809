"""`.provenance` of the package's results: the CLI's record of a run (docs/provenance.md), with
the same build, seeds and resolved configuration as `susp simulate --json`'s, and a
configuration that reads back to the same run."""

from __future__ import annotations

import pytest

import susp


def test_a_run_records_what_the_cli_records(cli):
    doc = cli.json("simulate", "--road", "random", "--seed", "7", "--duration", "1")
    run = susp.simulate("random", seed=7, duration=1.0)
    p, expected = run.provenance, doc["provenance"]
    assert p["susp"] == expected["susp"]
    assert p["config"] == expected["config"]
    assert p["gains"] == expected["gains"]
    assert p["run"]["seeds"] == expected["run"]["seeds"] == {"road.random.seed": 7}
    assert p["run"]["function"] == "susp.simulate"
    assert (p["run"]["isa"], p["run"]["lanes"]) == ("scalar", 1)
    assert p["run"]["wall_seconds"] >= 0.0
    assert "files" not in p


def test_the_recorded_configuration_runs_the_same_bits():
    run = susp.simulate("bump", "lqr", duration=0.5, ts=1e-3)
    again = susp.simulate(config=run.provenance["config"])
    assert again.settings["controller"] == "lqr"
    assert again.metrics == run.metrics


def test_tune_and_compare_carry_their_record():
    result = susp.tune("random", cycles=1, colony=6, seed=3, threads=1)
    seeds = result.provenance["run"]["seeds"]
    assert seeds == {"tune.seed": 3, "road.random.seed": 0}
    assert result.provenance["config"]["tune"]["colony"] == 6
    assert result.provenance["run"]["threads"] == 1
    rows = susp.compare("bump", "fstsmc", duration=0.5, as_frame=False, threads=2)
    assert rows.provenance["run"]["function"] == "susp.compare"
    assert rows.provenance["run"]["threads"] == 2
    assert rows.provenance["config"]["sim"]["duration"] == 0.5
    pd = pytest.importorskip("pandas")
    frame = susp.compare("bump", "fstsmc", duration=0.5, as_frame=True)
    assert isinstance(frame, pd.DataFrame)
    assert frame.attrs["provenance"]["config"] == rows.provenance["config"]


def test_a_robustness_sweep_records_its_seeds():
    sweep = susp.robust(3, spread=0.1, seed=5, roads="random", duration=0.5, threads=1)
    p = sweep.provenance
    assert p["run"]["function"] == "susp.robust"
    assert p["run"]["seeds"] == {"road.random.seed": 0, "uncertainty.seed": 5}
    assert p["config"]["sim"]["duration"] == 0.5
