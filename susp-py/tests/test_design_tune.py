"""`susp.tune` with the design keys of a config (`[tune.objective]`, `[tune.constraints]`):
the same library call and bits as `susp tune`, not the paper's cost."""

from __future__ import annotations

import json

import pytest

import susp

BASE = """
[sim]
duration = 0.6
[tune]
colony = 10
seed = 3
"""

DESIGN = (
    BASE
    + """
[tune.objective]
weighted_rms_accel_m_s2 = 1.0
[tune.constraints]
peak_susp_defl_m = 0.08
"""
)


def gains_file(path):
    """The `key = value` lines of a gains.toml (no tomllib before Python 3.11)."""
    out = {}
    for line in path.read_text().splitlines():
        if "=" in line and not line.lstrip().startswith("#"):
            key, value = (part.strip() for part in line.split("=", 1))
            out[key] = float(value)
    return out


def test_design_keys_are_the_clis_search_and_not_the_papers_cost(cli, tmp_path):
    config = tmp_path / "design.toml"
    config.write_text(DESIGN)
    done = cli.run("tune", "--config", str(config), "--cycles", "2", "--json")
    # 0 feasible, 1 infeasible: the gains are written either way
    assert done.returncode in (0, 1), done.stderr
    doc = json.loads(done.stdout)
    result = susp.tune(config=config, cycles=2)

    written = gains_file(cli.out / "gains.toml")
    assert {k: written[k] for k in susp.TUNED_GAINS} == result.gains == doc["best_gains"]
    s = result.summary
    for key in (
        "best_cost",
        "paper_cost",
        "passive_cost",
        "evaluations",
        "feasible",
        "best_violation",
        "plants",
    ):
        assert s[key] == doc[key], key
    for name in ("passive", "paper", "tuned"):
        assert s["metrics"][name] == doc["metrics"][name], name
    assert list(result.history["best_cost"]) == [h["best_cost"] for h in doc["history"]]
    assert list(result.history["feasible_fraction"]) == [
        h["feasible_fraction"] for h in doc["history"]
    ]

    # the objective and the constraint are reported
    assert s["objective"] == {"weighted_rms_accel_m_s2": 1.0}
    (row,) = s["constraints"]
    assert (row["road"], row["key"], row["bound"]) == ("bump", "peak_susp_defl_m", 0.08)
    assert row["worst"] == doc["summary"]["roads"][0]["rows"][
        [r["key"] for r in doc["summary"]["roads"][0]["rows"]].index("peak_susp_defl_m")
    ]["cells"][-1]["worst"]
    assert row["holds"] == (row["worst"] <= 0.08) == s["feasible"]
    assert "peak_susp_defl_m" in s["text"] and "weighted_rms_accel_m_s2" in s["text"]

    # the paper's cost on the same search finds other gains at another cost
    paper = susp.tune(config=BASE, cycles=2)
    assert paper.summary["objective"] == {} and paper.summary["constraints"] == []
    assert paper.gains != result.gains
    assert paper.summary["best_cost"] != s["best_cost"]
    assert paper.summary["passive_cost"] == 3.0  # w1 + w2 + w3, each term J/J = 1
    assert s["passive_cost"] == 1.0  # a_w / a_w(passive)


def test_a_front_is_refused_naming_the_cli():
    config = DESIGN + '[tune.pareto]\nobjectives = ["weighted_rms_accel_m_s2", "rms_tire_load_ratio"]\n'
    with pytest.raises(susp.ConfigError, match=r"tune\.pareto.*susp tune --pareto"):
        susp.tune(config=config, cycles=1)


def test_a_tune_through_a_model_loop_returns_the_tuned_loop_gains(cli, tmp_path):
    # through flow the search tunes k_f in place of kp, ki, kd; the result carries it as the
    # CLI's gains.toml does, and through the paper's PID there is none
    config = tmp_path / "flow.toml"
    config.write_text(BASE + '[force_loop]\nkind = "flow"\n')
    done = cli.run("tune", "--config", str(config), "--cycles", "1")
    assert done.returncode in (0, 1), done.stderr
    result = susp.tune(config=config, cycles=1)
    text = (cli.out / "gains.toml").read_text()
    top, table = text.split("\n[force_loop]\n")
    written = {}
    for line in table.splitlines():
        if "=" in line:
            key, value = (part.strip() for part in line.split("=", 1))
            written[key] = value.strip('"') if key == "kind" else float(value)
    assert result.force_loop == written
    assert result.force_loop["kind"] == "flow" and set(result.force_loop) == {"kind", "k_f"}
    assert 10.0 <= result.force_loop["k_f"] <= 2000.0
    top_gains = {}
    for line in top.splitlines():
        if "=" in line and not line.lstrip().startswith("#"):
            key, value = (part.strip() for part in line.split("=", 1))
            top_gains[key] = float(value)
    assert {k: top_gains[k] for k in susp.TUNED_GAINS} == result.gains
    # and it runs as given back
    k_f = result.force_loop["k_f"]
    run = susp.simulate(
        config=BASE + f'[force_loop]\nkind = "flow"\nk_f = {k_f!r}\n', gains=result.gains
    )
    # the CLI's gains file gives the same run, its loop applied; a config naming another loop
    # is refused naming both
    from_file = susp.simulate(config=BASE, gains=cli.out / "gains.toml")
    assert from_file.metrics == run.metrics
    with pytest.raises(susp.ConfigError, match=r"force_loop\.kind.*flow"):
        susp.simulate(
            config=BASE + '[force_loop]\nkind = "backstepping"\n', gains=cli.out / "gains.toml"
        )
    assert susp.tune(config=BASE, cycles=1).force_loop is None


def test_the_optimizer_and_budget_keys_are_the_clis(cli, tmp_path):
    # tune.optimizer = "de" and tune.evaluations in a config, read through the library: the
    # same gains and history as `susp tune` on that config; cmaes by keyword as by --optimizer
    config = tmp_path / "de.toml"
    text = DESIGN.replace("[tune]\n", '[tune]\noptimizer = "de"\nevaluations = 120\npopulation = 20\n')
    config.write_text(text)
    done = cli.run("tune", "--config", str(config), "--json")
    assert done.returncode in (0, 1), done.stderr
    doc = json.loads(done.stdout)
    result = susp.tune(config=config)
    assert result.summary["evaluations"] == doc["evaluations"] == 120
    written = gains_file(cli.out / "gains.toml")
    assert {k: written[k] for k in susp.TUNED_GAINS} == result.gains == doc["best_gains"]
    assert list(result.history["best_cost"]) == [h["best_cost"] for h in doc["history"]]
    # generations of 20 after the initial 20: 0, 20, ..., 120 evaluations
    assert list(result.history["evaluations"]) == list(range(20, 121, 20))

    done = cli.run("tune", "--config", str(tmp_path / "de.toml"), "--optimizer", "cmaes", "--json")
    assert done.returncode in (0, 1), done.stderr
    by_flag = json.loads(done.stdout)
    by_keyword = susp.tune(config=config, optimizer="cmaes")
    assert by_keyword.gains == by_flag["best_gains"]
    assert by_keyword.summary["evaluations"] == 120
    assert by_keyword.gains != result.gains

    with pytest.raises(susp.ConfigError, match=r"tune\.optimizer.*\"pso\".*abc.*de.*cmaes"):
        susp.tune(config=BASE, optimizer="pso")
