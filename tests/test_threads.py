"""The worker threads give their cores back soon after a frame (libgomp's busy-wait)."""

import os

from viewer.threads import SPIN_ROUNDS, release_cores_after_frames


def test_the_busy_wait_is_shortened_unless_the_user_chose(monkeypatch):
    monkeypatch.delenv("GOMP_SPINCOUNT", raising=False)
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    release_cores_after_frames()
    assert os.environ["GOMP_SPINCOUNT"] == str(SPIN_ROUNDS)
    monkeypatch.setenv("GOMP_SPINCOUNT", "123")
    release_cores_after_frames()
    assert os.environ["GOMP_SPINCOUNT"] == "123"  # the user's value wins
    monkeypatch.delenv("GOMP_SPINCOUNT")
    monkeypatch.setenv("OMP_WAIT_POLICY", "active")
    release_cores_after_frames()
    assert "GOMP_SPINCOUNT" not in os.environ  # so does a wait policy
