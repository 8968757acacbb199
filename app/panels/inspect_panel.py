"""The vertex inspector's panel: type a vertex id, read its position, its image and its scores.

The panel only asks and shows: a request goes out as :attr:`InspectPanel.go_requested`;
the controller checks the id, inspects the vertex and hands back a
:class:`~app.model.vertex_inspection.VertexInspection` or the reason it was refused.
"""

from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from ..model.vertex_inspection import VertexInspection

__all__ = ["InspectPanel"]

#: colour of a refusal (an id out of range)
REFUSED_STYLE = "color: #e06060"
#: the readout while nothing is inspected
PROMPT = "type a vertex id, click a vertex, or hover one and press I"


class InspectPanel(QWidget):
    """Role, vertex id, options and the inspected vertex's readout.

    Signals
    -------
    go_requested(str, str)
        Role and the typed id text (Return in the id box, or the Go button).
    """

    go_requested = Signal(str, str)

    def __init__(self) -> None:
        super().__init__()
        self.role_combo = QComboBox()
        for role in ("source", "target"):
            self.role_combo.addItem(role, role)
        self.id_edit = QLineEdit()
        self.id_edit.setPlaceholderText("vertex id")
        self.id_edit.setToolTip("a vertex id of the chosen mesh; Return goes to it")
        self.go_button = QPushButton("Go")
        self.centre_box = QCheckBox("centre the view on it")
        self.centre_box.setChecked(True)
        self.follow_box = QCheckBox("follow left clicks (navigate tool)")
        self.follow_box.setChecked(True)
        self.follow_box.setToolTip("a left click without dragging inspects the clicked vertex")
        self.status = QLabel("")
        self.status.setWordWrap(True)
        self.readout = QLabel(PROMPT)
        self.readout.setWordWrap(True)
        self.readout.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.readout.setAlignment(Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft)
        row = QHBoxLayout()
        row.addWidget(self.role_combo)
        row.addWidget(self.id_edit, 1)
        row.addWidget(self.go_button)
        form = QFormLayout()
        form.addRow("vertex", row)
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.centre_box)
        layout.addWidget(self.follow_box)
        layout.addWidget(self.status)
        layout.addWidget(self.readout, 1)
        self.id_edit.returnPressed.connect(self._go)
        self.go_button.clicked.connect(self._go)

    def _go(self) -> None:
        self.go_requested.emit(self.role(), self.id_edit.text())

    def role(self) -> str:
        """The chosen mesh, ``"source"`` or ``"target"``."""
        return self.role_combo.currentData()

    def set_request(self, role: str, vertex: int) -> None:
        """Show a request made elsewhere (a click, the hovered vertex) in the role and id boxes."""
        self.role_combo.setCurrentIndex(self.role_combo.findData(role))
        self.id_edit.setText(str(vertex))

    def show_inspection(self, inspection: VertexInspection | None) -> None:
        """Show a vertex's readout (None: nothing inspected)."""
        self.status.setText("")
        self.status.setStyleSheet("")
        self.readout.setText(PROMPT if inspection is None else "\n".join(inspection.lines()))

    def show_refusal(self, text: str) -> None:
        """Say why a request was refused (the readout keeps the last vertex)."""
        self.status.setStyleSheet(REFUSED_STYLE)
        self.status.setText(text)

    def text(self) -> str:
        """The readout's text."""
        return self.readout.text()
