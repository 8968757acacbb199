"""gmds_core must never import a GUI toolkit."""

import subprocess
import sys


def test_importing_the_core_loads_no_gui_package():
    code = (
        "import sys, gmds_core, gmds_core.cli.main;"
        "bad = [m for m in ('PySide6', 'vtk', 'pyvista', 'pyvistaqt', 'qtpy') if m in sys.modules];"
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
