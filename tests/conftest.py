"""Shared fixtures: a real database of each kind, the app, clients with club keys, the job drain.

Every test that uses ``settings`` (or ``app``/``client``) runs twice: on SQLite (a fresh copy of a
migrated file) and on PostgreSQL (one database per test session, created at 127.0.0.1:5432 from
``JUMPLAB_TEST_POSTGRES_URL``, migrated once, emptied before each test, dropped at the end).

An API test that runs a job::

    def test_something(client, club, drain):
        club_id, headers = club
        job = client.post("/api/v1/...", headers=headers, json={...}).json()["job"]
        drain()                       # runs every runnable job in this process
        assert client.get(f"/api/v1/jobs/{job['id']}", headers=headers).json()["status"] == "succeeded"
"""

from __future__ import annotations

import os
import shutil
import uuid
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy import text
from sqlalchemy.engine import make_url

from service.config import Settings
from service.db import make_engine
from service.migrate import upgrade
from service.models import Base

ADMIN_KEY = "test-admin-key"
PG_SERVER_URL = os.environ.get("JUMPLAB_TEST_POSTGRES_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/postgres")
DATABASES = ["sqlite", "postgresql"]


@pytest.fixture(scope="session")
def sqlite_template(tmp_path_factory) -> Path:
    """A migrated SQLite file; each test gets a copy."""
    path = tmp_path_factory.mktemp("sqlite-template") / "jumplab.db"
    upgrade(f"sqlite:///{path}")
    return path


@pytest.fixture(scope="session")
def postgres_database():
    """URL of a fresh, migrated PostgreSQL database for this test session (dropped afterwards)."""
    server = make_engine(PG_SERVER_URL, isolation_level="AUTOCOMMIT")
    name = f"jumplab_test_{uuid.uuid4().hex[:10]}"
    try:
        with server.connect() as conn:
            conn.execute(text(f'CREATE DATABASE "{name}"'))
    except Exception as exc:  # pragma: no cover - depends on the machine
        server.dispose()
        if os.environ.get("JUMPLAB_TEST_SKIP_POSTGRES") == "1":
            pytest.skip(f"PostgreSQL not reachable at {PG_SERVER_URL}")
        pytest.fail(
            f"PostgreSQL is not reachable at {PG_SERVER_URL} ({exc.__class__.__name__}). Start it (.ci/run does), "
            "point JUMPLAB_TEST_POSTGRES_URL at one, or set JUMPLAB_TEST_SKIP_POSTGRES=1 to run SQLite only."
        )
    url = make_url(PG_SERVER_URL).set(database=name).render_as_string(hide_password=False)
    try:
        upgrade(url)
        engine = make_engine(url)
        yield url, engine
        engine.dispose()
    finally:
        with server.connect() as conn:
            conn.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
        server.dispose()


@pytest.fixture(params=DATABASES)
def database_url(request, tmp_path) -> str:
    """An empty, migrated database: SQLite or PostgreSQL (the test runs once for each)."""
    if request.param == "sqlite":
        path = tmp_path / "jumplab.db"
        shutil.copyfile(request.getfixturevalue("sqlite_template"), path)
        return f"sqlite:///{path}"
    url, engine = request.getfixturevalue("postgres_database")
    tables = ", ".join(t.name for t in Base.metadata.sorted_tables)
    with engine.begin() as conn:
        conn.execute(text(f"TRUNCATE {tables} RESTART IDENTITY CASCADE"))
    return url


def make_settings(database_url: str, tmp_path: Path, **overrides) -> Settings:
    """Settings for tests: short leases, backoffs and polls so the queue tests run in seconds."""
    values = dict(
        data_dir=tmp_path / "data",
        database_url=database_url,
        storage_url=(tmp_path / "storage").as_uri(),
        admin_key=ADMIN_KEY,
        max_upload_bytes=8 * 1024 * 1024,
        job_lease_s=3.0,
        job_backoff_base_s=0.05,
        job_backoff_max_s=1.0,
        job_timeout_s=60.0,
        job_cancel_grace_s=2.0,
        worker_poll_s=0.05,
        worker_shutdown_grace_s=1.0,
    )
    values.update(overrides)
    return Settings(**values)


@pytest.fixture
def settings(database_url, tmp_path) -> Settings:
    return make_settings(database_url, tmp_path)


@pytest.fixture
def app(settings):
    from service.app import create_app

    return create_app(settings)


@pytest.fixture
def client(app):
    from fastapi.testclient import TestClient

    with TestClient(app) as test_client:
        yield test_client


@pytest.fixture
def admin_headers() -> dict[str, str]:
    return {"Authorization": f"Bearer {ADMIN_KEY}"}


def _new_club(client, admin_headers, name: str) -> tuple[int, dict[str, str]]:
    response = client.post("/api/v1/clubs", json={"name": name}, headers=admin_headers)
    assert response.status_code == 201, response.text
    body = response.json()
    return body["id"], {"Authorization": f"Bearer {body['api_key']}"}


@pytest.fixture
def club(client, admin_headers) -> tuple[int, dict[str, str]]:
    """(club_id, headers with the club's bearer key)."""
    return _new_club(client, admin_headers, "SC Aurora")


@pytest.fixture
def other_club(client, admin_headers) -> tuple[int, dict[str, str]]:
    """A second club, for isolation tests."""
    return _new_club(client, admin_headers, "TV Borealis")


@pytest.fixture
def drain(settings):
    """``drain()`` runs every runnable job in this process and answers how many it ran."""
    from worker.runner import drain as drain_queue

    return lambda: drain_queue(settings)


def write_test_clip(path: Path, *, frames: int = 12, size: tuple[int, int] = (64, 48), fps: float = 30.0, seed: int = 0) -> Path:
    """A small MJPG AVI with a moving bright square (never committed: made at test time)."""
    import cv2

    width, height = size
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (width, height))
    assert writer.isOpened(), "OpenCV cannot write MJPG AVI here"
    rng = np.random.default_rng(seed)
    for i in range(frames):
        image = rng.integers(0, 40, (height, width, 3), dtype=np.uint8)
        x = 2 + (i * 3) % max(width - 10, 1)
        image[10:18, x : x + 8] = (0, 0, 255)
        writer.write(image)
    writer.release()
    return path


@pytest.fixture
def make_clip(tmp_path):
    """``make_clip(frames=12, size=(64, 48), fps=30.0)`` -> path of a fresh test AVI."""
    counter = iter(range(10**6))

    def _make(**kwargs) -> Path:
        return write_test_clip(tmp_path / f"clip-{next(counter)}.avi", **kwargs)

    return _make


@pytest.fixture
def athlete(client, club) -> dict:
    """A long jumper of ``club``."""
    _, headers = club
    body = {"name": "Mia Example", "discipline": "long_jump", "sex": "female", "height_m": 1.72, "mass_kg": 61.0}
    response = client.post("/api/v1/athletes", json=body, headers=headers)
    assert response.status_code == 201, response.text
    return response.json()


@pytest.fixture
def jump(client, club, athlete) -> dict:
    """A long jump of ``athlete``."""
    _, headers = club
    response = client.post("/api/v1/jumps", json={"athlete_id": athlete["id"], "jump_type": "long_jump"}, headers=headers)
    assert response.status_code == 201, response.text
    return response.json()
