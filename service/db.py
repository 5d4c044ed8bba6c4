"""Engine, sessions and the per-request transaction.

SQLite gets WAL mode (readers never block the writer), a busy timeout, foreign keys, and
``BEGIN IMMEDIATE`` for every transaction: a transaction takes the write lock when it starts, so
it never fails half-way when it first writes. A session made with ``read_only_sessions`` begins
``DEFERRED`` instead and never blocks writers, for long reads such as a job loading its inputs.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Request
from sqlalchemy import Engine, create_engine, event
from sqlalchemy.orm import Session, sessionmaker

SQLITE_BUSY_TIMEOUT_MS = 30_000


def make_engine(url: str, **kwargs) -> Engine:
    """An engine for ``url``; SQLite connections get the pragmas described in the module docstring."""
    if not url.startswith("sqlite"):
        return create_engine(url, pool_pre_ping=True, **kwargs)
    kwargs.setdefault("pool_size", 20)  # readers run side by side in WAL mode
    kwargs.setdefault("max_overflow", 20)
    engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": SQLITE_BUSY_TIMEOUT_MS / 1000}, **kwargs)

    @event.listens_for(engine, "connect")
    def _sqlite_pragmas(dbapi_connection, _record):
        dbapi_connection.isolation_level = None  # we emit BEGIN ourselves, below
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_TIMEOUT_MS}")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    @event.listens_for(engine, "begin")
    def _sqlite_begin(connection):
        mode = connection.get_execution_options().get("sqlite_begin", "IMMEDIATE")
        connection.exec_driver_sql(f"BEGIN {mode}")

    return engine


def session_factory(engine: Engine, info: dict | None = None) -> sessionmaker[Session]:
    """Sessions that keep loaded attributes after commit (responses are built from them).

    ``info`` becomes each session's ``session.info`` (the app puts its storage and job settings there).
    """
    return sessionmaker(engine, expire_on_commit=False, info=info or {})


def read_only_sessions(engine: Engine, info: dict | None = None) -> sessionmaker[Session]:
    """Sessions for reading only; on SQLite they never hold the write lock."""
    return sessionmaker(engine.execution_options(sqlite_begin="DEFERRED"), expire_on_commit=False, info=info or {})


READ_METHODS = ("GET", "HEAD", "OPTIONS")


def get_session(request: Request) -> Iterator[Session]:
    """FastAPI dependency: one transaction per request, committed when the endpoint returns.

    GET requests get a read-only transaction (on SQLite it takes no write lock, so readers never
    queue behind writers): a GET handler must not write. Use it as ``SessionDep`` so the commit
    happens before the response is sent.
    """
    state = request.app.state
    factory: sessionmaker[Session] = state.read_session_factory if request.method in READ_METHODS else state.session_factory
    with factory.begin() as session:
        yield session


SessionDep = Annotated[Session, Depends(get_session, scope="function")]
