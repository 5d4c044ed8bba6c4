"""Hostile or odd input never gets a 500: every answer is a 4xx in the contract's error shape."""

from __future__ import annotations

import json

import pytest

BIG = 10**20
ATHLETE = {"name": "a", "discipline": "long_jump", "sex": "male", "height_m": 1.8, "mass_kg": 70}

CASES = [
    ("GET", f"/api/v1/athletes/{BIG}", None, 422),
    ("GET", f"/api/v1/athletes/{2**40}", None, (404, 422)),  # fits SQLite's 64-bit ids, not PostgreSQL's int4
    ("GET", "/api/v1/athletes/-1", None, 404),
    ("GET", f"/api/v1/jobs/{BIG}", None, 422),
    ("GET", f"/api/v1/athletes?offset={BIG}", None, 422),
    ("GET", f"/api/v1/jumps?athlete_id={BIG}", None, 422),
    ("POST", "/api/v1/jumps", {"athlete_id": BIG, "jump_type": "long_jump"}, 422),
    ("POST", "/api/v1/athletes", {**ATHLETE, "name": "x" * 10_000}, 422),
    ("POST", "/api/v1/athletes", {**ATHLETE, "height_m": "tall"}, 422),
    ("POST", "/api/v1/athletes", [1, 2], 422),
    ("PATCH", "/api/v1/athletes/1", "not an object", 422),
    ("GET", f"/api/v1/jumps/1/clip/frames/{BIG}.png", None, 404),  # no such jump
    ("GET", "/api/v1/jumps/1/clip/frames/-3.png", None, 422),
]


@pytest.mark.parametrize("method,path,body,status", CASES, ids=[f"{m} {p[:40]}" for m, p, _, _ in CASES])
def test_bad_input_is_a_clear_4xx(client, club, method, path, body, status):
    _, headers = club
    content = json.dumps(body) if body is not None else None
    response = client.request(method, path, content=content, headers={**headers, "Content-Type": "application/json"})
    assert response.status_code in (status if isinstance(status, tuple) else (status,)), response.text
    assert response.json()["error"]["message"]


def test_nul_in_text_is_refused_or_kept_but_never_500(client, club):
    _, headers = club
    response = client.post("/api/v1/athletes", json={**ATHLETE, "name": "Ann\x00a"}, headers=headers)
    assert response.status_code in (201, 422), response.text  # SQLite stores it; PostgreSQL cannot
    if response.status_code == 422:
        assert response.json()["error"]["code"] == "value_out_of_range"
        assert client.get("/api/v1/athletes", headers=headers).json()["total"] == 0
