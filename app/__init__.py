"""The interactive desktop viewer of gmds (PySide6 + pyvistaqt)."""
