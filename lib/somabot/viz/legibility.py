"""Whether a matplotlib figure can be read where it is shown, measured on the drawn
figure: its smallest text in screen pixels, and labels that overlap another label, a
curve or an arrow, or legends placed over the data.

Every somabot figure is saved at :data:`SHOWN_DPI` and shown at its natural size (the
book and the report scroll a figure sideways inside its box rather than shrink it), so
``font size (pt) * SHOWN_DPI / 72`` is the size of its text on the reader's screen.
:func:`png` writes that measurement into the PNG file (text chunks), where the
browser test reads it back and scales it by the width the browser gives the image.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

from matplotlib.axis import Tick
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch
from matplotlib.path import Path
from matplotlib.text import Annotation, Text
from matplotlib.transforms import Bbox
from mpl_toolkits.mplot3d.art3d import Text3D

#: Dots per inch at which figures are saved and shown: 1 inch of figure = 100 screen px.
SHOWN_DPI = 100
#: The smallest text a reader is asked to read, in CSS pixels.
MIN_TEXT_PX = 10.0
#: Keys of the PNG text chunks that carry the measurement.
KEY_MIN_TEXT_PX = "somabot:min-text-px"
KEY_SMALLEST = "somabot:smallest-text"
KEY_OVERLAPS = "somabot:overlaps"
#: Bounding boxes are shrunk by this much (px) before testing, so that glyph boxes
#: which merely touch do not count as overlapping.
_SLACK = 1.0


@dataclass(frozen=True)
class Legibility:
    """What a reader meets in a figure drawn at ``dpi``."""

    min_text_px: float
    smallest: str
    overlaps: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return self.min_text_px >= MIN_TEXT_PX and not self.overlaps


def _drawn_ticks(axis) -> set[int]:
    """Ids of the tick labels an axis draws: ticks inside its view interval."""
    lo, hi = sorted(axis.get_view_interval())
    span = (hi - lo) * 1e-9
    out = set()
    for tick in axis.get_major_ticks() + axis.get_minor_ticks():
        if lo - span <= tick.get_loc() <= hi + span:
            out.update(id(t) for t in (tick.label1, tick.label2) if t.get_visible())
    return out


def _texts(fig) -> list[Text]:
    """Every text the figure draws (not the tick labels outside an axis' view, not the
    axes that are switched off)."""
    drawn_ticks: set[int] = set()
    hidden: set[int] = set()
    tick_labels = {id(t) for tick in fig.findobj(Tick) for t in (tick.label1, tick.label2)}
    for ax in fig.axes:
        axes_objects = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else [])
        for axis in axes_objects:
            if ax.axison and ax.get_visible() and axis.get_visible():
                drawn_ticks |= _drawn_ticks(axis)
            else:
                hidden.update(id(t) for t in axis.findobj(Text))
        if not ax.get_visible():
            hidden.update(id(t) for t in ax.findobj(Text))
    out = []
    for t in fig.findobj(Text):
        if id(t) in hidden or not t.get_visible() or not t.get_text().strip():
            continue
        if id(t) in tick_labels and id(t) not in drawn_ticks:
            continue
        out.append(t)
    return out


def _is_3d(ax) -> bool:
    return getattr(ax, "name", "") == "3d"


def _shrunk(b: Bbox) -> Bbox:
    return Bbox.from_extents(b.x0 + _SLACK, b.y0 + _SLACK, b.x1 - _SLACK, b.y1 - _SLACK)


def _name(t: Text) -> str:
    return repr(t.get_text().replace("\n", " ")[:40])


def _curves(ax):
    """The data curves and arrows of a 2-D axes, as (artist, polylines in display
    coordinates, clip box)."""
    for line in ax.lines:
        if not isinstance(line, Line2D) or not line.get_visible():
            continue
        if line.get_linestyle() in ("None", "", " ") or len(line.get_xydata()) < 2:
            continue
        path = line.get_transform().transform_path(line.get_path())
        yield line, _polylines(path), ax.bbox if line.get_clip_on() else None
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch) and p.get_visible()]
    arrows += [a.arrow_patch for a in ax.texts
               if isinstance(a, Annotation) and a.arrow_patch is not None and a.get_visible()]
    for p in arrows:
        yield p, _polylines(p.get_transform().transform_path(p.get_path())), None


def _polylines(path: Path) -> list:
    """A display path as plain polylines (curves flattened, CLOSEPOLY's placeholder
    vertex dropped), which ``Path.intersects_bbox`` reads correctly."""
    return [poly for poly in path.to_polygons(closed_only=False) if len(poly) >= 2]


def measure(fig, dpi: float = SHOWN_DPI) -> Legibility:
    """Draw ``fig`` at ``dpi`` and measure its smallest text and its overlaps."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = _texts(fig)
    if texts:
        smallest = min(texts, key=lambda t: t.get_fontsize())
        min_px = smallest.get_fontsize() * dpi / 72
        smallest_name = smallest.get_text()[:40]
    else:
        min_px, smallest_name = float("inf"), ""

    legends = [lg for lg in fig.findobj(Legend) if lg.get_visible()]
    in_legend = {id(t) for lg in legends for t in lg.findobj(Text)}
    # Labels whose places are compared: 2-D texts (a 3-D text's box is not kept after
    # drawing: it is placed by the view) and legends as whole boxes.
    boxes: list[tuple[object, str, Bbox]] = []
    for t in texts:
        if id(t) in in_legend or isinstance(t, Text3D):
            continue
        boxes.append((t, _name(t), _shrunk(t.get_window_extent(renderer))))
    for lg in legends:
        boxes.append((lg, "the legend", _shrunk(lg.get_window_extent(renderer))))

    overlaps: list[str] = []
    for i, (_, name_a, box_a) in enumerate(boxes):
        for _, name_b, box_b in boxes[i + 1:]:
            if box_a.overlaps(box_b):
                overlaps.append(f"{name_a} overlaps {name_b}")
    for ax in fig.axes:
        if _is_3d(ax) or not ax.get_visible():
            continue
        data_area = _shrunk(ax.bbox)
        for lg in legends:
            if _shrunk(lg.get_window_extent(renderer)).overlaps(data_area):
                overlaps.append("the legend lies over the data area of an axes")
        for artist, path, clip in _curves(ax):
            for owner, name, box in boxes:
                if getattr(owner, "arrow_patch", None) is artist:
                    continue  # an annotation's own arrow starts at its text
                area = Bbox.intersection(box, clip) if clip is not None else box
                if area is None or area.width <= 0 or area.height <= 0:
                    continue
                if any(Path(poly).intersects_bbox(area, filled=False) for poly in path):
                    kind = "an arrow" if isinstance(artist, FancyArrowPatch) else "a curve"
                    overlaps.append(f"{name} overlaps {kind}")
    return Legibility(min_px, smallest_name, tuple(dict.fromkeys(overlaps)))


def png(fig, dpi: float = SHOWN_DPI) -> bytes:
    """The figure as PNG at ``dpi`` (tight box), with its :func:`measure` in text chunks."""
    seen = measure(fig, dpi)
    metadata = {
        KEY_MIN_TEXT_PX: f"{seen.min_text_px:.2f}",
        KEY_SMALLEST: seen.smallest,
        KEY_OVERLAPS: "\n".join(seen.overlaps),
    }
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", metadata=metadata)
    return buf.getvalue()


def read_png(data: bytes) -> dict[str, str] | None:
    """The measurement a PNG from :func:`png` carries, or None for any other PNG."""
    from PIL import Image

    info = Image.open(io.BytesIO(data)).text
    if KEY_MIN_TEXT_PX not in info:
        return None
    return {k: info.get(k, "") for k in (KEY_MIN_TEXT_PX, KEY_SMALLEST, KEY_OVERLAPS)}


__all__ = ["MIN_TEXT_PX", "SHOWN_DPI", "Legibility", "measure", "png", "read_png"]
