"""An IPython extension that shows matplotlib figures as somabot's pictures are meant
to be read: saved at :data:`~somabot.viz.legibility.SHOWN_DPI` (shown at their natural
size, 1 inch = 100 px) with their measured text size and overlaps in the PNG
(:func:`somabot.viz.legibility.png`).

Load it after ``%matplotlib inline`` (which installs its own figure formatter)::

    %matplotlib inline
    %load_ext somabot.viz.notebook
"""

from __future__ import annotations

from matplotlib.figure import Figure

from somabot.viz import legibility


def load_ipython_extension(ip) -> None:
    ip.display_formatter.formatters["image/png"].for_type(Figure, legibility.png)


def unload_ipython_extension(ip) -> None:
    ip.display_formatter.formatters["image/png"].pop(Figure, None)
