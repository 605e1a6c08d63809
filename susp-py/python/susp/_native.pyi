"""Type stubs of the native part (`susp-py/src/lib.rs`). Use the wrappers in `susp` instead:
they resolve configs, overrides and gains and build the result objects."""

from typing import Any

import numpy as np
import numpy.typing as npt

COLUMNS: list[str]
METRICS: list[str]
TUNED_GAINS: list[str]
UNCERTAIN_PARAMETERS: list[str]
ROADS: list[str]
CONTROLLERS: list[str]
SEMI_ACTIVE_CONTROLLERS: list[str]

# config: TOML text, a dict or None (built-in); config_path names the file the text came from.
# overrides: (dotted config key, value, label named in messages) per keyword argument.
# gains: a dict over the config's [gains], the path of a gains file, or None.

def check(
    config: str | dict[str, Any] | None,
    config_path: str | None,
    overrides: list[tuple[str, Any, str]],
    gains: str | dict[str, Any] | None,
) -> None:
    """Raises ConfigError when the configuration or the gains are invalid."""

def car_metrics(model: str) -> list[str]:
    """The metric keys of a run of the model ("quarter", "half", "full"), in table order."""

def car_columns(model: str) -> list[str]:
    """The columns of a run of the model, in CSV order."""

def simulate(
    config: str | dict[str, Any] | None,
    config_path: str | None,
    overrides: list[tuple[str, Any, str]],
    gains: str | dict[str, Any] | None,
    every: int,
) -> dict[str, Any]:
    """{"settings": dict, "columns": {name: float64 array}, "metrics": dict | None,
    "divergence": dict | None, "provenance": JSON text}"""

def tune(
    config: str | dict[str, Any] | None,
    config_path: str | None,
    overrides: list[tuple[str, Any, str]],
    gains: str | dict[str, Any] | None,
    threads: int,
) -> dict[str, Any]:
    """{"gains": dict, "history": {name: array}, "summary": dict, "provenance": JSON text,
    "interrupt": exception | None}"""

def compare(
    config: str | dict[str, Any] | None,
    config_path: str | None,
    overrides: list[tuple[str, Any, str]],
    gains: str | dict[str, Any] | None,
    roads: list[str],
    controllers: list[str],
    threads: int,
) -> dict[str, Any]:
    """{"rows": [{"road", "controller", "metrics": dict | None, "divergence": dict | None}],
    "provenance": JSON text}"""

def robust_chunk(
    config: str | dict[str, Any] | None,
    config_path: str | None,
    overrides: list[tuple[str, Any, str]],
    gains: str | dict[str, Any] | None,
    roads: list[str],
    controllers: list[str],
    seed: int,
    spread: float,
    start: int,
    stop: int,
    threads: int,
) -> dict[str, Any]:
    """{"factors": (n, 7) array, "cells": [{"road", "controller", "finite": (n,) bool array,
    "metrics": (n, len(METRICS)) array}], "provenance": JSON text} for the draws start..stop
    of the sweep."""

def robust_summary(
    finite: npt.NDArray[np.bool_], metrics: npt.NDArray[np.float64]
) -> dict[str, Any]:
    """{"runs", "finite_fraction", "metrics": {key: {"p5", "median", "p95"}}}"""
