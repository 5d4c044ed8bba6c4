"""Alembic migrations of the JumpLab database (run them with `jumplab migrate`)."""
