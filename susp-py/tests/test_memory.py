"""Issue 33: a call whose arrays cannot be held raises MemoryError, naming what to change, and
the interpreter survives it (the next call works), under a real memory limit."""

import subprocess
import sys
import textwrap

import pytest

import susp


def _run_limited(code: str) -> subprocess.CompletedProcess:
    """Runs ``code`` in a fresh interpreter whose address space is limited to 3 GiB."""
    prelude = textwrap.dedent(
        """
        import resource
        limit = 3 * 1024**3
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        import susp
        """
    )
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_AS and /proc are Linux's")
def test_a_run_too_large_for_the_memory_limit_raises_and_the_next_call_works():
    # 4000 s at 0.1 ms keeps 40 million rows of 13 columns: 4.2 GB under a 3 GiB limit
    out = _run_limited(
        """
        try:
            susp.simulate(road="bump", duration=4000.0)
        except MemoryError as e:
            print("MemoryError:", e)
        else:
            raise SystemExit("no MemoryError")
        run = susp.simulate(road="bump", duration=0.5)
        print("next run:", len(run), "rows")
        """
    )
    assert out.returncode == 0, out.stderr
    assert "MemoryError: the run's 13 columns of 40000001 rows (duration = 4000 s" in out.stdout
    assert "need 4.2 GB" in out.stdout and "`every`" in out.stdout
    assert "next run: 5001 rows" in out.stdout


def test_a_sweep_too_large_for_memory_raises_before_it_runs():
    # 10^12 draws: terabytes, more than any machine has
    with pytest.raises(MemoryError, match=r"the sweep's draws 0\.\.1000000000000 on 1"):
        susp.robust(10**12)
    # and the process goes on
    assert len(susp.simulate(road="bump", duration=0.1)) == 1001
