"""Run a job generator in a QThread and hand its reports to the GUI thread.

``GeneratorWorker`` mirrors superqt's GeneratorWorker: it steps the generator, emits each
report, and between two steps checks a stop flag; on stop it closes the generator (the
core's cancel point). ``JobRunner`` keeps one job at a time, coalesces progress (the GUI
sees at most one report per ``interval_ms``) and starts a queued job once the last ends.
"""

from __future__ import annotations

import threading
import traceback

from PySide6.QtCore import QObject, Qt, QThread, QTimer, Signal, Slot

from gmds_core.generators import drain

__all__ = ["GeneratorWorker", "JobRunner"]


class _StopRequested(Exception):
    """Raised between two steps of a job whose stop was requested (never inside the job)."""


class GeneratorWorker(QObject):
    """Steps ``job.steps()`` in the thread it was moved to.

    Signals
    -------
    progress(object)
        An :class:`~gmds_core.IterationReport`.
    done(object)
        The generator's return value.
    failed(object, str)
        The exception and its formatted traceback.
    cancelled()
    """

    progress = Signal(object)
    done = Signal(object)
    failed = Signal(object, str)
    cancelled = Signal()

    def __init__(self, job) -> None:
        super().__init__()
        self.job = job
        self._stop = threading.Event()

    def request_stop(self) -> None:
        """Ask the job to stop at its next yield; call it from the GUI thread."""
        self._stop.set()

    @Slot()
    def run(self) -> None:
        """Step the generator to its end, a stop request, or an exception."""
        steps = self.job.steps()
        try:
            try:
                self._raise_if_stopped()
                result = drain(steps, self._emit)
            except _StopRequested:
                steps.close()
                self.cancelled.emit()
                return
            self.done.emit(result)
        except Exception as exc:  # any failure of the job ends up in a dialog, not a crash
            self.failed.emit(exc, traceback.format_exc())

    def _emit(self, report) -> None:
        """Hand a report on, then stop before the next step if asked to (the cancel point)."""
        self.progress.emit(report)
        self._raise_if_stopped()

    def _raise_if_stopped(self) -> None:
        if self._stop.is_set():
            raise _StopRequested


class JobRunner(QObject):
    """One background job at a time, with coalesced progress.

    Signals
    -------
    started(object)
        The job.
    progress(object)
        A list of the reports since the last delivery (at most one delivery per interval).
    finished(object)
        The job, after its generator returned.
    cancelled(object)
        The job, stopped at a yield; its attributes hold what it had done.
    failed(object, object, str)
        The job, the exception and the traceback.
    idle()
        No job is running any more (after any of the three endings).
    """

    started = Signal(object)
    progress = Signal(object)
    finished = Signal(object)
    cancelled = Signal(object)
    failed = Signal(object, object, str)
    idle = Signal()

    def __init__(self, parent: QObject | None = None, interval_ms: int = 40) -> None:
        super().__init__(parent)
        self._thread: QThread | None = None
        self._worker: GeneratorWorker | None = None
        self._queued = None
        self._pending: list = []
        self._ending: tuple | None = None
        self._flush = QTimer(self)
        self._flush.setInterval(interval_ms)
        self._flush.timeout.connect(self._deliver)

    @property
    def busy(self) -> bool:
        """Whether a job is running (or stopping)."""
        return self._thread is not None

    @property
    def job(self):
        """The running job, or None."""
        return self._worker.job if self._worker else None

    def start(self, job) -> None:
        """Run ``job`` now, or once the running job has stopped (which is asked to stop)."""
        if self.busy:
            self._queued = job
            self.cancel()
            return
        thread = QThread()
        worker = GeneratorWorker(job)
        worker.moveToThread(thread)
        thread.started.connect(worker.run)
        worker.progress.connect(self._on_progress)
        worker.done.connect(self._on_done)
        worker.failed.connect(self._on_failed)
        worker.cancelled.connect(self._on_cancelled)
        for ending in (worker.done, worker.failed, worker.cancelled):
            # quit from the worker thread itself, so the thread ends even while the GUI thread waits
            ending.connect(thread.quit, Qt.ConnectionType.DirectConnection)
        thread.finished.connect(self._on_thread_finished)
        self._thread, self._worker, self._ending = thread, worker, None
        self._flush.start()
        thread.start()
        self.started.emit(job)

    def cancel(self) -> None:
        """Stop the running job at its next yield (within one iteration)."""
        if self._worker is not None:
            self._worker.request_stop()

    def drop_queued(self) -> None:
        """Forget a job waiting for the running one to stop."""
        self._queued = None

    def shutdown(self, msecs: int = 30000) -> bool:
        """Drop the queued job, stop the running one and wait for its thread (closing the window).

        Returns
        -------
        bool
            Whether the thread has ended (then no running QThread is destroyed with the window).
        """
        self.drop_queued()
        self.cancel()
        return self.wait(msecs)

    def wait(self, msecs: int = 30000) -> bool:
        """Block until the worker thread has ended (for closing the window)."""
        return self._thread.wait(msecs) if self._thread is not None else True

    @Slot(object)
    def _on_progress(self, report) -> None:
        if self.sender() is not self._worker:  # a report of an earlier job, delivered late
            return
        self._pending.append(report)

    @Slot()
    def _deliver(self) -> None:
        if self._pending:
            reports, self._pending = self._pending, []
            self.progress.emit(reports)

    @Slot(object)
    def _on_done(self, job) -> None:
        self._ending = ("finished", job)

    @Slot(object, str)
    def _on_failed(self, exc, text: str) -> None:
        self._ending = ("failed", exc, text)

    @Slot()
    def _on_cancelled(self) -> None:
        self._ending = ("cancelled",)

    @Slot()
    def _on_thread_finished(self) -> None:
        self._flush.stop()
        self._deliver()  # the last report before the ending
        job = self._worker.job
        self._worker.deleteLater()
        self._thread.deleteLater()
        self._thread = self._worker = None
        ending = self._ending or ("cancelled",)
        if ending[0] == "finished":
            self.finished.emit(job)
        elif ending[0] == "failed":
            self.failed.emit(job, ending[1], ending[2])
        else:
            self.cancelled.emit(job)
        queued, self._queued = self._queued, None
        if queued is not None:
            self.start(queued)
        else:
            self.idle.emit()
