"""A club never sees another club's data: every endpoint answers 404 as for a missing object."""

from __future__ import annotations

import pytest


@pytest.fixture
def b_objects(client, other_club, make_clip, drain):
    """Club B's athlete, jump, clip and job."""
    _, headers = other_club
    athlete = client.post(
        "/api/v1/athletes", json={"name": "B", "discipline": "long_jump", "sex": "male", "height_m": 1.8, "mass_kg": 70}, headers=headers
    ).json()
    jump = client.post("/api/v1/jumps", json={"athlete_id": athlete["id"], "jump_type": "long_jump"}, headers=headers).json()
    clip = client.put(
        f"/api/v1/jumps/{jump['id']}/clip", content=make_clip().read_bytes(), headers={**headers, "Content-Type": "video/x-msvideo"}
    ).json()
    drain()
    return {"athlete": athlete["id"], "jump": jump["id"], "job": clip["job"]["id"]}


def test_other_clubs_objects_answer_404(client, club, other_club, b_objects, make_clip):
    _, a = club
    _, b = other_club
    athlete, jump, job = b_objects["athlete"], b_objects["jump"], b_objects["job"]
    calls = [
        ("GET", "/api/v1/athletes/{athlete}", None),
        ("PATCH", "/api/v1/athletes/{athlete}", {"name": "hijacked"}),
        ("DELETE", "/api/v1/athletes/{athlete}", None),
        ("POST", "/api/v1/jumps", {"athlete_id": "{athlete}", "jump_type": "long_jump"}),
        ("GET", "/api/v1/jumps/{jump}", None),
        ("PATCH", "/api/v1/jumps/{jump}", {"notes": "hijacked"}),
        ("DELETE", "/api/v1/jumps/{jump}", None),
        ("GET", "/api/v1/jumps/{jump}/clip", None),
        ("GET", "/api/v1/jumps/{jump}/clip/frames/0.png", None),
        ("GET", "/api/v1/jumps/{jump}/clip/poster.png", None),
        ("GET", "/api/v1/jobs/{job}", None),
        ("POST", "/api/v1/jobs/{job}/cancel", None),
    ]

    def fill(template, ids):
        if isinstance(template, dict):
            return {k: int(fill(v, ids)) if v == "{athlete}" else v for k, v in template.items()}
        return template.format(**ids) if template else template

    theirs = {"athlete": athlete, "jump": jump, "job": job}
    nobodys = {"athlete": 99999, "jump": 99999, "job": 99999}
    for method, path, body in calls:
        response = client.request(method, fill(path, theirs), json=fill(body, theirs), headers=a)
        assert response.status_code == 404, (method, path, response.text)
        missing = client.request(method, fill(path, nobodys), json=fill(body, nobodys), headers=a)
        assert missing.status_code == 404 and response.json()["error"] == missing.json()["error"] | {
            "message": response.json()["error"]["message"]
        }, (method, path)

    upload = client.put(f"/api/v1/jumps/{jump}/clip", content=make_clip().read_bytes(), headers={**a, "Content-Type": "video/x-msvideo"})
    assert upload.status_code == 404

    for path in ("/api/v1/athletes", "/api/v1/jumps", f"/api/v1/jumps?athlete_id={athlete}", "/api/v1/jobs"):
        assert client.get(path, headers=a).json()["total"] == 0, path

    # club B's data is untouched
    assert client.get(f"/api/v1/athletes/{athlete}", headers=b).json()["name"] == "B"
    b_jump = client.get(f"/api/v1/jumps/{jump}", headers=b).json()
    assert b_jump["notes"] is None and b_jump["clip"]["status"] == "ready"
    assert client.get(f"/api/v1/jumps/{jump}/clip/frames/0.png", headers=b).status_code == 200
    assert client.get(f"/api/v1/jobs/{job}", headers=b).json()["status"] == "succeeded"
