"""What the user works on: the document (meshes, seeds, mask, truth, result and its views), undo, unsaved state."""
