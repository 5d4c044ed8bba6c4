"""Exceptions a job handler raises, and what the queue makes of them."""

from __future__ import annotations

from service.jobs.queue import JobCancelled, LeaseLost

__all__ = ["JobError", "JobCancelled", "LeaseLost"]


class JobError(Exception):
    """A permanent failure found while running (bad input, missing data): the job ends ``failed``
    with this code and message, without retrying. Write the message for a coach: what is wrong and
    how to fix it. Any other exception is taken as transient and retried with backoff.
    """

    def __init__(self, code: str, message: str):
        super().__init__(message)
        self.code = code
        self.message = message
