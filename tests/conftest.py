"""Shared fixtures: an isolated $GRASPSIM_HOME per test session, so no test touches the user's."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def session_home(tmp_path_factory):
    """One home for the session: the CoACD cache is shared, so equal meshes decompose once."""
    return tmp_path_factory.mktemp("graspsim_home")


@pytest.fixture(autouse=True)
def graspsim_home(session_home, monkeypatch):
    monkeypatch.setenv("GRASPSIM_HOME", str(session_home))
    yield session_home
    objects = session_home / "objects"
    if objects.is_dir():
        import shutil

        shutil.rmtree(objects)
