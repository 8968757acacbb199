"""The routing of the views' mouse events to the tools (seed pairs, mask brush) and the hover readout."""

from __future__ import annotations

from ..model.document import Document
from ..views.correspondence_view import CorrespondenceView
from ..views.mesh_view import MeshView
from .mask_brush import MaskBrush
from .seed_tool import SeedTool

__all__ = ["PointerRouting"]


class PointerRouting:
    """Connects every view's press, drag, release and hover to the tools that use them.

    Each tool ignores events while it is not active, so presses, drags and releases go to
    both; a hover shows the brush cursor while painting, else the point's image on the
    other surface once a result has views.

    Parameters
    ----------
    views : dict of str to MeshView
    seed_tool : SeedTool
    mask_brush : MaskBrush
    colours : CorrespondenceView
    document : Document
    """

    def __init__(
        self,
        views: dict[str, MeshView],
        seed_tool: SeedTool,
        mask_brush: MaskBrush,
        colours: CorrespondenceView,
        document: Document,
    ) -> None:
        self.seed_tool, self.mask_brush, self.colours, self.document = (
            seed_tool,
            mask_brush,
            colours,
            document,
        )
        for view in views.values():
            view.pressed.connect(self.on_pressed)
            view.dragged.connect(self.on_dragged)
            view.released.connect(self.on_released)
            view.missed.connect(self.on_missed)
            view.hovered.connect(self.on_hovered)

    def on_pressed(self, role: str, vertex: int, position) -> None:
        """Left button down on a view."""
        self.seed_tool.on_pressed(role, vertex, position)
        self.mask_brush.on_pressed(role, vertex, position)

    def on_dragged(self, role: str, vertex: int, position) -> None:
        """Mouse moved with the left button down."""
        self.seed_tool.on_dragged(role, vertex, position)
        self.mask_brush.on_dragged(role, vertex, position)

    def on_released(self, role: str) -> None:
        """Left button up."""
        self.seed_tool.on_released(role)
        self.mask_brush.on_released(role)

    def on_missed(self, role: str) -> None:
        """Left button down off the surface: the active tool says so."""
        self.seed_tool.on_missed(role)
        self.mask_brush.on_missed(role)

    def on_hovered(self, role: str, vertex: int, position) -> None:
        """Mouse moved without a button."""
        if self.mask_brush.mode is not None:
            self.mask_brush.show_cursor(role, vertex, position)
        elif self.document.analysis is not None:
            self.colours.on_hovered(role, vertex, position)
