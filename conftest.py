"""Print the notebook suite's time and peak kernel memory after every test run (issue 6).

The lessons must run in under 3 minutes on two cores and under 1.5 GB of memory (Binder
gives about 2 GB). nbval runs each notebook in its own kernel, a child process of pytest,
so the largest resident size among finished children is the largest kernel's.
"""

from __future__ import annotations

import sys

pytest_plugins = ["tests.notebook_outputs"]  # looks at what each executed notebook shows

BUDGET_SECONDS = 180.0
BUDGET_MIB = 1500.0
_seen: dict[str, float] = {}
_others: set[str] = set()  # other test files: their subprocesses count in RUSAGE_CHILDREN too


def pytest_runtest_logreport(report):
    """Add each notebook cell's setup, call and teardown time to its notebook."""
    path = report.nodeid.split("::")[0]
    if path.endswith(".ipynb"):
        _seen[path] = _seen.get(path, 0.0) + report.duration
    else:
        _others.add(path)


def pytest_terminal_summary(terminalreporter):
    """Print the notebooks' total time, the largest kernel's memory and the slowest notebook."""
    if not _seen:
        return
    seconds = sum(_seen.values())
    line = f"notebooks: {len(_seen)} run in {seconds:.1f} s (budget {BUDGET_SECONDS:.0f} s)"
    try:
        import resource
    except ImportError:  # not on Windows
        pass
    else:
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        mib = peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes vs KiB
        if _others:  # site builds, Binder's pip, chromium... ran as children as well
            line += (f"; largest child process {mib:.0f} MiB (kernels and the other tests' "
                     f"subprocesses: run the notebooks alone to see the kernels' own against "
                     f"the budget of {BUDGET_MIB:.0f} MiB)")
        else:
            line += f"; largest kernel {mib:.0f} MiB (budget {BUDGET_MIB:.0f} MiB)"
    slowest = max(_seen, key=_seen.get)
    line += f"; slowest {slowest.rsplit('/', 1)[-1]} {_seen[slowest]:.1f} s"
    terminalreporter.write_line(line)
