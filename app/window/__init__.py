"""The main window and its parts: menus and actions, session commands, the Calculus controller."""
