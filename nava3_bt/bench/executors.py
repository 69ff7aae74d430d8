"""Where episodes run: a local process pool (default) or a Ray cluster (extra `.[ray]`).

Both take picklable `EpisodeSpec`s and yield result rows as episodes finish, in any order;
the caller sorts. Every episode carries its own seed, so the worker count and the order
of completion never change a result.
"""

from __future__ import annotations

import abc
import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from nava3_bt.bench.protocol import EpisodeSpec, run_episode
from nava3_bt.errors import UserError


def _worker_setup(watch_parent: bool = False) -> None:
    # One episode per process at a time: torch's own threads would fight the other workers.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)
    if watch_parent:
        # A killed `nava3 bench` (SIGKILL, or SIGTERM to it alone) must not leave workers
        # running episodes for nobody: exit when the parent process is gone.
        parent = os.getppid()

        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _pool_worker_setup() -> None:
    _worker_setup(watch_parent=True)


class EpisodeExecutor(abc.ABC):
    name: str

    @abc.abstractmethod
    def run(self, specs: Iterable[EpisodeSpec]) -> Iterator[dict[str, Any]]:
        """Run every episode; yield rows as they finish."""

    def close(self) -> None:  # noqa: B027 - most executors hold nothing
        """Release workers."""


# A worker's memory grows by 60-80 MB an episode under the noisy conditions (native
# allocations that outlive the episode's scene): over a 250-episode run that would be ~9 GB
# per worker. A fresh worker after this many episodes bounds it; seeds make it invisible.
EPISODES_PER_WORKER = 10


class ProcessExecutor(EpisodeExecutor):
    """A pool of spawned worker processes (spawn: no fork of a threaded, torch-loaded parent).

    Each worker is replaced after `episodes_per_worker` episodes so its memory stays bounded.
    """

    name = "process"

    def __init__(
        self,
        workers: int,
        episode: Callable[[EpisodeSpec], dict] = run_episode,
        episodes_per_worker: int = EPISODES_PER_WORKER,
    ) -> None:
        if episodes_per_worker < 1:
            raise UserError(f"episodes per worker must be at least 1, not {episodes_per_worker}")
        self.workers = workers
        self.episode = episode
        self.episodes_per_worker = episodes_per_worker

    def run(self, specs: Iterable[EpisodeSpec]) -> Iterator[dict[str, Any]]:
        specs = list(specs)
        if self.workers == 1:
            _worker_setup()
            for spec in specs:
                yield self.episode(spec)
            return
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(
            self.workers,
            mp_context=context,
            initializer=_pool_worker_setup,
            max_tasks_per_child=self.episodes_per_worker,
        ) as pool:
            # Keep a bounded queue so an interrupt does not leave hundreds of episodes queued.
            pending: set[Future] = set()
            queue = iter(specs)
            try:
                for spec in queue:
                    pending.add(pool.submit(self.episode, spec))
                    if len(pending) >= 2 * self.workers:
                        break
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in done:
                        yield future.result()
                        spec = next(queue, None)
                        if spec is not None:
                            pending.add(pool.submit(self.episode, spec))
            except BaseException:
                for future in pending:
                    future.cancel()
                raise


class RayExecutor(EpisodeExecutor):
    """Episodes as Ray tasks: `address=None` starts a local Ray; "auto" joins a cluster."""

    name = "ray"

    def __init__(self, workers: int, address: str | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise UserError("the ray executor needs Ray: pip install .[ray]") from None
        self._ray = ray
        if not ray.is_initialized():
            ray.init(
                address=address,
                num_cpus=None if address else workers,
                include_dashboard=False,
                log_to_driver=False,
                runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}},
            )
        self._remote = ray.remote(num_cpus=1)(_ray_episode)

    def run(self, specs: Iterable[EpisodeSpec]) -> Iterator[dict[str, Any]]:
        ray = self._ray
        pending = [self._remote.remote(spec) for spec in specs]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])

    def close(self) -> None:
        self._ray.shutdown()


def _ray_episode(spec: EpisodeSpec) -> dict[str, Any]:
    _worker_setup()
    return run_episode(spec)


EXECUTORS = {"process": ProcessExecutor, "ray": RayExecutor}


def make_executor(name: str, workers: int, address: str | None = None) -> EpisodeExecutor:
    if name == "ray":
        return RayExecutor(workers, address)
    if name == "process":
        return ProcessExecutor(workers)
    raise UserError(f"unknown executor {name!r}: use one of {', '.join(EXECUTORS)}")
