"""The HTML reports of ``limbkit process``, importable under this older name: they live in
:mod:`limbkit.pipeline.report`.
"""

from limbkit.pipeline.report import ANGLE_LABELS, angle_figure, figure_png, index_html, session_html

__all__ = ["ANGLE_LABELS", "angle_figure", "figure_png", "index_html", "session_html"]
