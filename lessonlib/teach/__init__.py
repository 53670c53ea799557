"""The teaching layer: demos, figures, exercises and the report.

The only part of lessonlib that imports ipywidgets or matplotlib; no mathematics of its own.

``demo``       the demo pattern: controls -> compute -> show -> one PNG
``demos``      the lessons' demos: ``graph_demo``, ``modes_demo``, ``inequality_demo``, ...
``plotting``   figures with alt text: ``graph_figure``, ``figure1``, ``regions_figure``, ...
``exercises``  the exercises' self-checks
``report``     ``python -m lessonlib reproduce``: the paper's claims beside computed numbers
"""

from .._lazy import lazy

__getattr__, __dir__ = lazy(__name__, ("demo", "demos", "exercises", "plotting", "report"))
