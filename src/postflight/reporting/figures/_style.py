"""House style of the report figures: fonts readable at 100 % zoom in the report's body column.

A font of ``s`` pt in a PNG rendered at ``dpi`` and ``w`` px wide, shown in the report
column (``max-width: 100%`` of 62rem = 992 CSS px), is ``s * dpi / 72 * min(w, 992) / w``
CSS px tall; it must be at least 12 CSS px (9 pt at 96 px/in). At the house ``DPI = 100``
and a width of at most 9.92 in no down-scaling happens and 9 pt gives 12.5 px.
"""

from __future__ import annotations

import functools

import matplotlib

matplotlib.use("Agg")
from matplotlib.text import Text  # noqa: E402

__all__ = ["COLUMN_PX", "MIN_CSS_PX", "DPI", "RC", "styled", "rendered_px", "text_sizes"]

COLUMN_PX = 992  # CSS px, the report body column (max-width 62rem)
MIN_CSS_PX = 12.0  # CSS px, 9 pt at 96 px/in
DPI = 100  # dots per inch of every report figure
RC = {"font.size": 10.0, "axes.titlesize": 10.0, "axes.labelsize": 10.0, "xtick.labelsize": 9.0,
      "ytick.labelsize": 9.0, "legend.fontsize": 9.0, "legend.title_fontsize": 9.0, "figure.titlesize": 10.5}


def styled(func):
    """Run a figure function with :data:`RC` in force (text artists take their size when created).

    Parameters
    ----------
    func : callable
        A figure function.

    Returns
    -------
    callable
        ``func`` wrapped in ``matplotlib.rc_context(RC)``.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(RC):
            return func(*args, **kwargs)

    return wrapper


def rendered_px(size_pt, dpi, png_width_px, column_px=COLUMN_PX):
    """CSS px height of a ``size_pt`` font in a PNG of ``png_width_px`` at ``dpi`` shown in the column.

    Parameters
    ----------
    size_pt : float, pt
        Font size in the figure.
    dpi : float, 1/in
        Resolution the PNG is rendered at.
    png_width_px : float, px
        Width of the PNG.
    column_px : float, CSS px
        Width of the report column the image is scaled down to when wider.

    Returns
    -------
    float, CSS px
    """
    return size_pt * dpi / 72.0 * min(png_width_px, column_px) / png_width_px


def text_sizes(fig):
    """``(fontsize pt, text)`` of every visible, non-empty text artist of ``fig`` (ticks included).

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    list of (float, str)
    """
    fig.canvas.draw()  # tick labels exist only once drawn
    out = []
    for t in fig.findobj(Text):
        if not (t.get_visible() and t.get_text().strip()):
            continue
        a = t.axes
        if a is not None and (not a.get_visible() or (not a.axison and t not in a.texts and t is not a.title)):
            continue  # the tick and axis labels of hidden axes are not drawn
        out.append((float(t.get_fontsize()), t.get_text()))
    return out
