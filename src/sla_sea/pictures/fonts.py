"""The width of text in the pictures, known without drawing it.

The layout decides where a model's name fits before anything is drawn, and the
picture is sized to hold its title and legends without a second drawing pass:
both need the width of a text in matplotlib's default font, DejaVu Sans (the
HTML report's SVG names it too). :func:`text_px` adds up the font's advance
widths; ``tests/test_picture_geometry.py`` checks it against matplotlib's measure.
"""

from __future__ import annotations

#: Pixels per inch of the pictures.
DPI = 110
#: Font size (points) of the model names in boxes.
NAME_PT = 8.0
#: Advance widths of the printable ASCII characters (32 to 126) in DejaVu Sans,
#: matplotlib's default font, in thousandths of an em; other characters count as wide.
_ADVANCE = (
    318, 401, 460, 838, 636, 950, 780, 275, 390, 390, 500, 838, 318, 361, 318, 337,
    636, 636, 636, 636, 636, 636, 636, 636, 636, 636, 337, 337, 838, 838, 838, 531,
    1000, 684, 686, 698, 770, 632, 575, 775, 752, 295, 295, 656, 557, 863, 748, 787,
    603, 787, 695, 635, 611, 732, 684, 989, 685, 611, 685, 390, 337, 390, 838, 500,
    500, 613, 635, 550, 635, 615, 352, 635, 634, 278, 278, 579, 278, 974, 634, 612,
    635, 635, 411, 521, 392, 634, 592, 818, 592, 592, 525, 636, 337, 636, 838,
)  # fmt: skip
_WIDE = 1000


def text_px(text: str, pt: float = NAME_PT) -> float:
    """Pixels ``text`` takes at ``pt`` points (DejaVu Sans, :data:`DPI`)."""
    em = sum(_ADVANCE[o - 32] if 32 <= (o := ord(c)) < 127 else _WIDE for c in text)
    return em / 1000 * pt * DPI / 72


def name_px(model: str) -> float:
    """Pixels a name needs written across a box at :data:`NAME_PT`, margins included."""
    return text_px(model) + 8
