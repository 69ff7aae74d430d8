"""Work off the tick thread (model calls, planning, captures): submit in initialise(), poll in
update(), cancel in terminate().

Worker threads never touch the blackboard; they return values that update() writes.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any


@dataclass
class CallRecord:
    """One model call as a report shows it: which model, what it was asked, what it said."""

    model: str
    method: str
    prompt: str
    reply: str = ""
    error: str = ""
    seconds: float = 0.0
    prompt_tokens: int = 0  # for models that count them (an OpenAI endpoint's usage)
    completion_tokens: int = 0
    finished: bool = False  # the call has returned or raised (a recorder waits for this)
    # What the leaf made of the reply ("refused", "points", "present", "absent", ...): set
    # by the leaf after the call, so refusals and checks show in recordings and the report.
    outcome: str = ""


@dataclass
class WorkerCall:
    """A submitted call. It stays outstanding until its leaf has taken the result (or
    cancelled it), so the sim runner can hold sim time still until then, however fast the
    worker was: that keeps simulated missions deterministic."""

    future: Future
    record: CallRecord
    cancelled: threading.Event = field(default_factory=threading.Event)
    taken: threading.Event = field(default_factory=threading.Event)
    visible_from_tick: int = 0
    executor: WorkerPool | None = None

    def done(self) -> bool:
        """Finished, and visible: a result never shows in the tick that asked for it, so a
        fast worker and a slow one lead the tree through the same ticks."""
        ticks = self.executor.ticks if self.executor is not None else self.visible_from_tick
        return ticks >= self.visible_from_tick and self.future.done()

    def result(self) -> Any:
        self.taken.set()
        return self.future.result()

    def cancel(self) -> None:
        self.cancelled.set()
        self.taken.set()
        self.future.cancel()


class WorkerPool:
    """A small thread pool for one kind of work, with optional injected latency (a slow remote VLM)."""

    def __init__(self, *, name: str, latency: float = 0.0, workers: int = 2) -> None:
        """`name` names the threads (nava3-<name>), as a profiler or py-spy shows them."""
        self.name = name
        self.latency = latency
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix=f"nava3-{name}")
        self.records: list[CallRecord] = []
        self._outstanding: list[WorkerCall] = []
        self._lock = threading.Lock()
        self.ticks = 0  # advanced by the runner after every tree tick

    def submit(
        self, model: str, method: str, prompt: str, fn: Callable[..., Any], *args: Any
    ) -> WorkerCall:
        record = CallRecord(model=model, method=method, prompt=prompt)
        cancelled = threading.Event()

        def run() -> Any:
            start = time.monotonic()
            try:
                if self.latency > 0.0:
                    # Wait like a remote model would, but give up early when cancelled.
                    cancelled.wait(self.latency)
                if cancelled.is_set():
                    raise CancelledCall(f"{model}.{method} cancelled")
                usage = getattr(getattr(fn, "__self__", None), "usage", None)
                before = (
                    (usage.prompt_tokens, usage.completion_tokens) if usage is not None else (0, 0)
                )
                value = fn(*args)
                record.reply = value if isinstance(value, str) else repr(value)
                if usage is not None:
                    record.prompt_tokens = usage.prompt_tokens - before[0]
                    record.completion_tokens = usage.completion_tokens - before[1]
                return value
            except Exception as exc:
                record.error = f"{type(exc).__name__}: {exc}"
                raise
            finally:
                record.seconds = time.monotonic() - start
                record.finished = True

        future = self._pool.submit(run)
        call = WorkerCall(
            future=future,
            record=record,
            cancelled=cancelled,
            visible_from_tick=self.ticks + 1,
            executor=self,
        )
        with self._lock:
            self.records.append(record)
            self._outstanding.append(call)
        return call

    def end_tick(self) -> None:
        """Called after each tree tick: results finished so far become visible."""
        self.ticks += 1

    def pending(self) -> bool:
        """Whether any call is queued, running, or finished but not yet taken by its leaf."""
        with self._lock:
            self._outstanding = [c for c in self._outstanding if not c.taken.is_set()]
            return bool(self._outstanding)

    def running(self) -> bool:
        """Whether any call not yet taken is still queued or running."""
        with self._lock:
            return any(not c.taken.is_set() and not c.future.done() for c in self._outstanding)

    def wait_idle(self, timeout: float | None = None) -> None:
        """Block until every outstanding call has finished running (taken or not)."""
        with self._lock:
            self._outstanding = [c for c in self._outstanding if not c.taken.is_set()]
            futures = [c.future for c in self._outstanding]
        for future in futures:
            with contextlib.suppress(Exception):  # cancelled or timed out: the leaf handles it
                future.exception(timeout=timeout)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)


class CancelledCall(RuntimeError):
    """A model call cancelled before it ran (its leaf was pre-empted)."""
