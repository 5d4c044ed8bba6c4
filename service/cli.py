"""The ``jumplab`` command: serve, api, worker, migrate, club create."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from service.config import Settings, settings_help

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000


def _settings(args) -> Settings:
    overrides = {}
    if getattr(args, "data_dir", None):
        overrides["data_dir"] = Path(args.data_dir)
    return Settings(**overrides)


def _serve_api(settings: Settings, host: str, port: int) -> None:
    import uvicorn

    from service.app import create_app

    uvicorn.run(create_app(settings), host=host, port=port, log_level="info", timeout_graceful_shutdown=10)


def cmd_serve(args) -> int:
    """API and workers together on the embedded default; Ctrl-C / SIGTERM stops them all."""
    from service.migrate import upgrade
    from worker.runner import start_workers, stop_workers

    settings = _settings(args)
    settings.data_dir.mkdir(parents=True, exist_ok=True)
    upgrade(settings.database_url)
    workers = start_workers(settings, args.workers)
    try:
        print(f"JumpLab on http://{args.host}:{args.port} (docs: /docs) with {args.workers} worker(s); data in {settings.data_dir.resolve()}", flush=True)
        _serve_api(settings, args.host, args.port)
    finally:
        stop_workers(workers, settings.worker_shutdown_grace_s + 5)
        print("JumpLab stopped.", flush=True)
    return 0


def cmd_api(args) -> int:
    settings = _settings(args)
    if args.migrate:
        from service.migrate import upgrade

        upgrade(settings.database_url)
    _serve_api(settings, args.host, args.port)
    return 0


def cmd_worker(args) -> int:
    from worker.runner import run_workers

    settings = _settings(args)
    run_workers(settings, args.concurrency or settings.worker_concurrency)
    return 0


def cmd_migrate(args) -> int:
    from service.migrate import upgrade

    settings = _settings(args)
    upgrade(settings.database_url)
    print("database is at the newest schema")
    return 0


def cmd_club_create(args) -> int:
    from service.clubs.service import create_club
    from service.db import make_engine, session_factory

    settings = _settings(args)
    engine = make_engine(settings.database_url)
    try:
        with session_factory(engine).begin() as session:
            club, key = create_club(session, name=args.name)
    finally:
        engine.dispose()
    print(f"club {club.id} ({club.name}); its key, shown only now:\n{key}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jumplab",
        description="JumpLab: jump analysis for sports clubs (API, workers, database).",
        epilog="Settings come from environment variables:\n" + settings_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True)

    def add(name: str, func, help_: str) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=help_, description=help_)
        sub.add_argument("--data-dir", help="folder of the embedded default (JUMPLAB_DATA_DIR; default ./jumplab-data)")
        sub.set_defaults(func=func)
        return sub

    serve = add("serve", cmd_serve, "Run the API and N workers on the embedded default (SQLite + local files); migrates first.")
    serve.add_argument("--host", default=DEFAULT_HOST)
    serve.add_argument("--port", type=int, default=DEFAULT_PORT)
    serve.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")

    api = add("api", cmd_api, "Run the API alone (scale-out).")
    api.add_argument("--host", default=DEFAULT_HOST)
    api.add_argument("--port", type=int, default=DEFAULT_PORT)
    api.add_argument("--migrate", action="store_true", help="apply migrations first")

    worker = add("worker", cmd_worker, "Run workers alone (scale-out): they need the database URL, the storage URL and, for S3, its endpoint.")
    worker.add_argument("--concurrency", type=int, default=None, help="jobs at once, one process each (JUMPLAB_WORKER_CONCURRENCY)")

    add("migrate", cmd_migrate, "Bring the database to the newest schema.")

    club = commands.add_parser("club", help="Manage clubs.")
    club_commands = club.add_subparsers(dest="club_command", required=True)
    create = club_commands.add_parser("create", help="Create a club and print its key (shown once).")
    create.add_argument("name")
    create.add_argument("--data-dir")
    create.set_defaults(func=cmd_club_create)
    return parser


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
