"""Clubs and their keys."""

from __future__ import annotations

from sqlalchemy.orm import Session

from service.auth import hash_key, new_club_key
from service.models import Club


def create_club(session: Session, *, name: str) -> tuple[Club, str]:
    """A new club and its key; the key is returned only here (the database keeps its hash)."""
    key = new_club_key()
    club = Club(name=name, api_key_hash=hash_key(key), api_key_prefix=key[:10])
    session.add(club)
    session.flush()
    return club, key


def club_to_dict(club: Club) -> dict:
    from service.jobs.service import iso

    return {"id": club.id, "name": club.name, "key_prefix": club.api_key_prefix, "created_at": iso(club.created_at)}
