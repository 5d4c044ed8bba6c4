"""Bearer keys: one per club, stored only as a sha256 hash; one operator (admin) key.

Keys are 256-bit random tokens, so a plain sha256 is the right hash (a slow password hash
protects guessable secrets; these are not guessable) and lets a key be found by its hash.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
from typing import Annotated

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy import select

from service.config import Settings
from service.db import SessionDep
from service.errors import ApiError
from service.models import Club

CLUB_KEY_PREFIX = "jlc_"
ADMIN_KEY_FILE = "admin_key"

_bearer = HTTPBearer(auto_error=False, description="A club key (or the admin key for POST /api/v1/clubs).")


def new_club_key() -> str:
    """A fresh random club key (shown once to the operator)."""
    return CLUB_KEY_PREFIX + secrets.token_urlsafe(32)


def hash_key(key: str) -> str:
    """sha256 hex digest of a key, as stored in ``clubs.api_key_hash``."""
    return hashlib.sha256(key.encode()).hexdigest()


def ensure_admin_key(settings: Settings) -> tuple[str, bool]:
    """The admin key, and whether it was generated just now.

    Taken from ``JUMPLAB_ADMIN_KEY`` where set; otherwise read from ``data_dir/admin_key``, which is
    created (mode 600) with a new random key at first start.
    """
    if settings.admin_key:
        return settings.admin_key, False
    path = settings.data_dir / ADMIN_KEY_FILE
    if path.exists():
        return path.read_text().strip(), False
    path.parent.mkdir(parents=True, exist_ok=True)
    key = "jla_" + secrets.token_urlsafe(32)
    path.touch(mode=0o600)
    path.write_text(key + "\n")
    return key, True


def _unauthorized(message: str) -> ApiError:
    return ApiError(401, "unauthorized", message, headers={"WWW-Authenticate": "Bearer"})


def _token(credentials: HTTPAuthorizationCredentials | None) -> str:
    if credentials is None or not credentials.credentials:
        raise _unauthorized("Send your club key as the header 'Authorization: Bearer <key>'.")
    return credentials.credentials


def current_club(
    session: SessionDep,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> Club:
    """FastAPI dependency: the club whose key the request carries (401 otherwise)."""
    return club_for_credentials(session, credentials)


def club_for_credentials(session, credentials: HTTPAuthorizationCredentials | None) -> Club:
    """The club whose key these credentials carry, or a 401 ApiError."""
    token = _token(credentials)
    club = session.scalar(select(Club).where(Club.api_key_hash == hash_key(token)))
    if club is None:
        raise _unauthorized("That key is not a club key; check it, or ask the operator for your club's key.")
    return club


def require_admin(
    request: Request,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> None:
    """FastAPI dependency: the request carries the operator's admin key (401 otherwise)."""
    token = _token(credentials)
    if not hmac.compare_digest(token.encode(), request.app.state.admin_key.encode()):
        raise _unauthorized("This needs the operator's admin key (JUMPLAB_ADMIN_KEY).")


CurrentClub = Annotated[Club, Depends(current_club)]
BearerCredentials = Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]
AdminOnly = Depends(require_admin)
