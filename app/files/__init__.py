"""The viewer's files: sessions and their autosave, masks, exports (npz, CSV, PNG, GIF), the recent-files list."""
