"""The half and full car from Python: the columns of the CLI's CSV, the metrics of its
compare.csv, bit for bit, and a Dask sweep over seeds that is the single runs."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, same_bits

import susp

FULL = REPO / "configs" / "full-car.toml"
HALF = REPO / "configs" / "half-car.toml"


def read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open() as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


@pytest.mark.parametrize(
    ("config", "model", "road", "controller"),
    [
        (FULL, "full", "bump", "fstsmc"),
        (HALF, "half", "random", "lqr"),
    ],
)
def test_a_cars_columns_are_the_clis_csv(cli, config, model, road, controller):
    done = cli.run(
        "simulate",
        "--config",
        str(config),
        "--road",
        road,
        "--controller",
        controller,
        "--duration",
        "0.7",
        "--every",
        "7",
    )
    assert done.returncode == 0, done.stderr
    header, body = read_csv(cli.out / f"{road}-{controller}.csv")
    run = susp.simulate(road, controller, config=config, duration=0.7, every=7)
    assert isinstance(run, susp.CarRun)
    assert run.model == model
    assert tuple(header) == susp.car_columns(model) == tuple(run.columns)
    assert len(run) == len(body) == 7000 // 7 + 1
    for i, name in enumerate(header):
        column = run.columns[name]
        assert column.dtype == np.float64
        # the CSV prints the shortest text that reads back to the same bits
        expected = np.array([float(r[i]) for r in body])
        assert same_bits(column, expected), name
    assert same_bits(run.seat_acc, run.columns["seat_acc"])
    # the run's metrics are the CLI's metrics.csv column, key by key, in its row order; it
    # prints the shortest text that reads back to the same bits
    mheader, mbody = read_csv(cli.out / f"{road}-metrics.csv")
    column = mheader.index(controller)
    keys = susp.car_metrics(model)
    assert [r[0] for r in mbody] == list(keys) == list(run.metrics)
    assert "vibration_total_m_s2" in keys
    assert f"rms_tire_load_ratio_{'rr' if model == 'full' else 'r'}" in keys
    for r in mbody:
        assert run.metrics[r[0]] == float(r[column]), r[0]


def test_the_half_cars_rear_preview_from_the_front_is_the_clis_csv(cli, tmp_path):
    """`[preview] rear_from_front` on the half car's centralized lqr (docs/preview.md): the
    same bits from Python as from the CLI, and a run other than the causal lqr's."""
    config = tmp_path / "half-preview.toml"
    config.write_text(HALF.read_text() + "\n[preview]\nrear_from_front = true\n")
    done = cli.run(
        "simulate",
        "--config",
        str(config),
        "--road",
        "random",
        "--controller",
        "lqr",
        "--duration",
        "0.7",
        "--every",
        "7",
    )
    assert done.returncode == 0, done.stderr
    header, body = read_csv(cli.out / "random-lqr.csv")
    run = susp.simulate("random", "lqr", config=config, duration=0.7, every=7)
    assert tuple(header) == tuple(run.columns)
    for i, name in enumerate(header):
        expected = np.array([float(r[i]) for r in body])
        assert same_bits(run.columns[name], expected), name
    causal = susp.simulate("random", "lqr", config=HALF, duration=0.7, every=7)
    assert not same_bits(run.columns["seat_acc"], causal.columns["seat_acc"])


def metrics_csv_rows(path: Path) -> dict[tuple[str, str], dict[str, str]]:
    header, body = read_csv(path)
    return {(r[0], r[1]): dict(zip(header[2:], r[2:])) for r in body}


@pytest.mark.parametrize(("config", "model"), [(FULL, "full"), (HALF, "half")])
def test_a_cars_compare_is_the_clis_compare_csv(cli, config, model):
    done = cli.run(
        "compare",
        "--config",
        str(config),
        "--controllers",
        "fstsmc,lqr,pid",
        "--duration",
        "0.8",
    )
    assert done.returncode == 0, done.stderr
    expected = metrics_csv_rows(cli.out / "compare.csv")
    rows = susp.compare(
        ["bump", "two-bumps", "random"],
        ["fstsmc", "lqr", "pid"],
        config=config,
        duration=0.8,
        as_frame=False,
    )
    keys = susp.car_metrics(model)
    assert [(r["road"], r["controller"]) for r in rows] == list(expected)
    for row in rows:
        cell = expected[(row["road"], row["controller"])]
        assert list(cell) == list(keys)
        for key in keys:
            # compare.csv prints the shortest text that reads back to the same bits
            assert row[key] == float(cell[key]), (row["road"], row["controller"], key)
        assert row["diverged"] is None
    # passive first on each road, the active ones in the lanes: a real difference between them
    first = rows[0]
    assert first["controller"] == "passive"
    assert first["vibration_total_m_s2"] != rows[1]["vibration_total_m_s2"]


def test_the_car_with_a_bad_key_or_an_unsupported_call_raises_naming_it():
    with pytest.raises(susp.ConfigError) as e:
        susp.simulate(config={"vehicle": {"model": "full", "body": {"m": -1.0}}})
    assert "vehicle.body.m" in str(e.value) and "-1" in str(e.value)
    with pytest.raises(susp.ConfigError) as e:
        susp.simulate(config={"vehicle": {"model": "tricycle"}})
    assert "vehicle.model" in str(e.value) and "tricycle" in str(e.value)
    # what runs the quarter car only says so, naming the key and its value
    with pytest.raises(susp.ConfigError) as e:
        susp.robust(4, config=FULL, duration=0.1)
    assert "vehicle.model" in str(e.value) and '"full"' in str(e.value)
    with pytest.raises(susp.ConfigError) as e:
        susp.tune(config=HALF, cycles=1, duration=0.1)
    assert "vehicle.model" in str(e.value) and '"half"' in str(e.value)
    with pytest.raises(susp.ConfigError) as e:
        susp.simulate(config={"vehicle": {"model": "half"}, "road": {"side": "left"}})
    assert "road.side" in str(e.value)
    with pytest.raises(ValueError):
        susp.car_metrics("tricycle")


def test_a_diverging_car_run_raises_with_its_partial_columns(cli, tmp_path):
    path = tmp_path / "tight.toml"
    path.write_text(FULL.read_text() + "\n[sim]\nmax_displacement = 0.001\n")
    done = cli.run("simulate", "--config", str(path), "--controller", "passive")
    assert done.returncode == 1
    header, partial = read_csv(cli.out / "bump-passive.partial.csv")
    with pytest.raises(susp.DivergenceError) as e:
        susp.simulate("bump", "passive", config=path)
    run = e.value.run
    assert isinstance(run, susp.CarRun) and run.metrics is None
    assert e.value.bound == 0.001
    assert len(run) == len(partial) > 1000
    for i, name in enumerate(header):
        assert same_bits(run.columns[name], np.array([float(r[i]) for r in partial])), name


def test_a_dask_sweep_over_two_seeds_of_the_full_car_is_two_single_runs():
    distributed = pytest.importorskip("distributed")
    import susp.dask

    kwargs = dict(roads="random", controllers=["fstsmc"], config=FULL, duration=0.6)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        client.wait_for_workers(2)
        sweep = susp.dask.compare_sweep(client, seeds=[3, 4], **kwargs)
    assert list(sweep) == [3, 4]
    keys = susp.car_metrics("full")
    single = {seed: susp.compare(**kwargs, road_seed=seed, as_frame=False) for seed in (3, 4)}
    for seed in (3, 4):
        assert len(sweep[seed]) == len(single[seed]) == 2
        for a, b in zip(sweep[seed], single[seed]):
            assert (a["road"], a["controller"]) == (b["road"], b["controller"])
            for key in keys:
                assert np.float64(a[key]).view(np.uint64) == np.float64(b[key]).view(np.uint64), key
    # the seeds give different roads
    assert sweep[3][1]["vibration_total_m_s2"] != sweep[4][1]["vibration_total_m_s2"]
    # and a bad key is refused on the client
    with pytest.raises(susp.ConfigError):
        with distributed.Client(processes=False, dashboard_address=None) as c:
            susp.dask.compare_sweep(c, seeds=[1], config={"vehicle": {"model": "ful"}})
