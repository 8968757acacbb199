"""A light line plot drawn with QPainter (stress against iteration, error curve).

A plotting library would be one more large dependency for two small curves; QPainter draws
thousands of points per frame without allocating anything on the VTK side.
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QPainter, QPainterPath, QPen
from PySide6.QtWidgets import QSizePolicy, QWidget

__all__ = ["LinePlot"]

#: least distance in pixels between two marker labels (closer ones keep their line, not their label)
MARKER_LABEL_GAP = 26


class LinePlot(QWidget):
    """One curve with optional vertical markers, linear or logarithmic in y.

    Parameters
    ----------
    title : str
    x_label, y_label : str
    log_y : bool
    """

    def __init__(
        self, title: str, x_label: str, y_label: str, log_y: bool = False, parent: QWidget | None = None
    ) -> None:
        super().__init__(parent)
        self.title, self.x_label, self.y_label, self.log_y = title, x_label, y_label, log_y
        self.setMinimumSize(220, 140)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Expanding)
        self._x = np.zeros(0)
        self._y = np.zeros(0)
        self._markers: list[tuple[float, str]] = []
        self.x_range: tuple[float, float] | None = None
        self.y_range: tuple[float, float] | None = None
        self.colour = QColor(80, 160, 255)

    @property
    def data(self) -> tuple[np.ndarray, np.ndarray]:
        """(n,) x and y of the curve."""
        return self._x.copy(), self._y.copy()

    @property
    def markers(self) -> list[tuple[float, str]]:
        """The (x, label) of every marker, in the order added."""
        return list(self._markers)

    def set_data(self, x: np.ndarray, y: np.ndarray) -> None:
        """Replace the curve."""
        self._x = np.asarray(x, dtype=np.float64).ravel()
        self._y = np.asarray(y, dtype=np.float64).ravel()
        self.update()

    def append(self, x: float, y: float) -> None:
        """Add one point to the curve."""
        self._x = np.append(self._x, x)
        self._y = np.append(self._y, y)
        self.update()

    def add_marker(self, x: float, label: str) -> None:
        """A vertical dashed line at ``x`` (level starts)."""
        self._markers.append((float(x), label))
        self.update()

    def clear(self) -> None:
        """Remove the curve and the markers."""
        self._x, self._y, self._markers = np.zeros(0), np.zeros(0), []
        self.update()

    def _y_values(self) -> np.ndarray:
        y = self._y
        if self.log_y:
            with np.errstate(divide="ignore", invalid="ignore"):
                y = np.log10(np.where(y > 0, y, np.nan))
        return y

    def paintEvent(self, event) -> None:  # noqa: N802 (Qt API)
        """Draw axes, curve and markers."""
        painter = QPainter(self)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        painter.fillRect(self.rect(), QColor(30, 33, 40))
        area = QRectF(self.rect()).adjusted(60, 22, -12, -30)
        painter.setPen(QColor(220, 220, 220))
        painter.drawText(QRectF(0, 2, self.width(), 18), Qt.AlignmentFlag.AlignHCenter, self.title)
        painter.drawText(
            QRectF(area.left(), area.bottom() + 12, area.width(), 16),
            Qt.AlignmentFlag.AlignHCenter,
            self.x_label,
        )
        painter.setPen(QPen(QColor(120, 120, 130), 1))
        painter.drawRect(area)
        y = self._y_values()
        ok = np.isfinite(self._x) & np.isfinite(y)
        x, y = self._x[ok], y[ok]
        if self.x_range:
            x0, x1 = self.x_range
        else:
            x0, x1 = (float(x.min()), float(x.max())) if len(x) else (0.0, 1.0)
        if self.y_range:
            y0, y1 = self.y_range
        else:
            y0, y1 = (float(y.min()), float(y.max())) if len(y) else (0.0, 1.0)
        if x1 <= x0:
            x1 = x0 + 1.0
        if y1 <= y0:
            y0, y1 = y0 - 0.5, y1 + 0.5

        def to_screen(px: float, py: float) -> QPointF:
            return QPointF(
                area.left() + (px - x0) / (x1 - x0) * area.width(),
                area.bottom() - (py - y0) / (y1 - y0) * area.height(),
            )

        painter.setPen(QColor(180, 180, 190))
        # the log axis is labelled with the values, not their exponents (0.032, not 1e-1.5)
        fmt = (lambda v: _tick(10.0**v)) if self.log_y else _tick
        painter.drawText(QRectF(0, area.top() - 6, 58, 14), Qt.AlignmentFlag.AlignRight, fmt(y1))
        painter.drawText(QRectF(0, area.bottom() - 8, 58, 14), Qt.AlignmentFlag.AlignRight, fmt(y0))
        painter.drawText(
            QRectF(area.left() - 30, area.bottom() + 1, 60, 14), Qt.AlignmentFlag.AlignHCenter, _tick(x0)
        )
        painter.drawText(
            QRectF(area.right() - 70, area.bottom() + 1, 80, 14), Qt.AlignmentFlag.AlignRight, _tick(x1)
        )
        painter.save()
        painter.translate(10, area.center().y())
        painter.rotate(-90)
        painter.drawText(
            QRectF(-area.height() / 2, -8, area.height(), 14), Qt.AlignmentFlag.AlignHCenter, self.y_label
        )
        painter.restore()
        painter.setClipRect(area)
        painter.setPen(QPen(QColor(150, 150, 90), 1, Qt.PenStyle.DashLine))
        labelled = -math.inf  # screen x of the last label drawn: labels closer than it would overlap
        for mx, label in self._markers:
            top = to_screen(mx, y1)
            painter.drawLine(top, to_screen(mx, y0))
            if top.x() - labelled >= MARKER_LABEL_GAP:
                painter.drawText(top + QPointF(3, 12), label)
                labelled = top.x()
        if len(x):
            path = QPainterPath(to_screen(x[0], y[0]))
            for px, py in zip(x[1:], y[1:], strict=True):
                path.lineTo(to_screen(px, py))
            painter.setPen(QPen(self.colour, 2))
            painter.drawPath(path)
            if len(x) < 2 or math.isclose(x[0], x[-1]):
                painter.setBrush(self.colour)
                painter.drawEllipse(to_screen(x[-1], y[-1]), 3, 3)
        painter.end()


def _tick(value: float) -> str:
    """An axis label: whole numbers as they are (1640), others with three significant digits (two under 0.001)."""
    if abs(value) >= 1 and float(value).is_integer() or abs(value) >= 1000:
        return f"{value:.0f}"
    if 0 < abs(value) < 1e-3:
        return f"{value:.1e}"  # 8.7e-05: short enough for the margin beside the axis title
    return f"{value:.3g}"
