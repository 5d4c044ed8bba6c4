"""A job that does nothing useful, for tests and the queue benchmark.

Payload (all optional): ``steps`` (progress points, default 1), ``sleep_s`` (per step),
``fail_times`` (raise a transient error on the first N attempts), ``permanent_error`` (raise
JobError), ``exit_code`` (the process exits hard in step 0, like a crash, on the first
``crash_times`` attempts, default every attempt).
"""

from __future__ import annotations

import os
import time

from worker.context import JobContext
from worker.errors import JobError


def run(ctx: JobContext) -> dict:
    p = ctx.payload
    steps = int(p.get("steps", 1))
    if ctx.attempt <= int(p.get("fail_times", 0)):
        raise RuntimeError(f"planned transient failure on attempt {ctx.attempt}")
    if p.get("permanent_error"):
        raise JobError("planned_error", str(p["permanent_error"]))
    for step in range(steps):
        if "exit_code" in p and ctx.attempt <= int(p.get("crash_times", 10**9)):
            os._exit(int(p["exit_code"]))
        ctx.progress(step / steps, f"step {step + 1} of {steps}")
        if p.get("sleep_s"):
            time.sleep(float(p["sleep_s"]))
    return {"steps": steps, "attempt": ctx.attempt, "pid": os.getpid()}
