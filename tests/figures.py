"""The matplotlib figures a piece of code saves, kept for their content (axes, curves, labels)."""
import contextlib
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.image import imread


@contextlib.contextmanager
def saved_figures():
    """Every figure saved inside the block, with the resolution it was saved at, by the path it was
    saved to (pyplot's figures too)."""
    figures = {}
    real = Figure.savefig

    def savefig(fig, fname, *args, **kwargs):
        real(fig, fname, *args, **kwargs)
        figures[Path(fname)] = fig, kwargs.get("dpi", fig.dpi)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Figure, "savefig", savefig)
        yield figures


def drawn(figures, path):
    """The figure saved to ``path``, checked to be the PNG there (its size in pixels)."""
    fig, dpi = figures[Path(path)]
    height, width = imread(path).shape[:2]
    assert (width, height) == tuple(np.round(fig.get_size_inches() * dpi).astype(int)), path
    return fig


def visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]
