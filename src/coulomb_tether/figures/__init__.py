"""Figures: one function per figure family, each drawing on a given ``ax=``.

Library code never calls ``plt.show()``; :func:`new_figure` makes headless (Agg)
figures without touching pyplot's global state.
"""

from matplotlib.figure import Figure


def new_figure(nrows=1, ncols=1, *, width=7.0, height=None, **kwargs):
    """A headless matplotlib figure and its axes (``Figure.subplots``)."""
    height = height or 2.6 * nrows + 0.6
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **kwargs)
    return fig, axes
