"""Long work off the GUI thread: the jobs, and the runner that steps them in a QThread.

A job is an object with

``label``
    What it is in the progress bar and the log ("solve", "analysis", "sequence").
``steps()``
    A generator run in the worker thread: each yield a progress report and a cancel point,
    its return value the job itself.
``on_started(window)``, ``on_reports(window, reports)``, ``on_finished(window)``,
``on_stopped(window, outcome)``
    Called in the GUI thread by the main window: each job applies its own outcome (to the
    document, the log, the calculus panels); ``outcome`` is ``"cancelled"`` or ``"failed"``.
"""
