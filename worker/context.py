"""What a job handler gets: its job, settings, storage, a database session, progress and on_commit."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import Any

from sqlalchemy.orm import Session, sessionmaker

from service.config import Settings
from service.jobs.queue import Claim
from service.storage import Storage

Beat = Callable[[float, str], None]


class JobContext:
    """One attempt at one job, as its handler sees it.

    - ``job_id``, ``kind``, ``club_id``, ``payload``, ``attempt``: the job.
    - ``settings``, ``storage``: the worker's.
    - ``session()``: a read-only database session (for loading inputs; it never blocks writers).
    - ``progress(fraction, stage)``: report progress (0-1) and what is being done. It is the job's
      cancellation point: it raises ``JobCancelled`` after a cancel request and ``LeaseLost`` when
      this attempt lost the job. Call it often (it is cheap: the heartbeat runs elsewhere).
    - ``on_commit(fn)``: ``fn(session)`` runs inside the transaction that marks the job succeeded,
      which only commits while this attempt still holds the lease. Write result rows there, so a
      result exists exactly when its job succeeded.
    """

    def __init__(
        self,
        claim: Claim,
        *,
        settings: Settings,
        storage: Storage,
        read_sessions: sessionmaker[Session],
        beat: Beat,
    ):
        self.job_id = claim.job_id
        self.kind = claim.kind
        self.club_id = claim.club_id
        self.payload: dict[str, Any] = dict(claim.payload)
        self.attempt = claim.attempt
        self.settings = settings
        self.storage = storage
        self._read_sessions = read_sessions
        self._beat = beat
        self.commit_hooks: list[Callable[[Session], None]] = []

    def __repr__(self) -> str:
        return f"JobContext(job_id={self.job_id}, kind={self.kind!r}, attempt={self.attempt})"

    @contextlib.contextmanager
    def session(self) -> Iterator[Session]:
        """A read-only session; changes made in it are rolled back (write results with on_commit)."""
        with self._read_sessions() as session:
            try:
                yield session
            finally:
                session.rollback()

    def progress(self, fraction: float, stage: str) -> None:
        """Report progress (0 to 1) and the stage; raises JobCancelled or LeaseLost (see class doc)."""
        self._beat(min(max(float(fraction), 0.0), 1.0), str(stage))

    def on_commit(self, fn: Callable[[Session], None]) -> None:
        """Run ``fn(session)`` in the job's fenced completion transaction."""
        self.commit_hooks.append(fn)
