"""The locked install: ``make test`` installs ``-c requirements.lock``, so the environment the
suite runs in holds exactly the locked versions, and the lock covers every requirement."""

from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

LOCK = Path(__file__).resolve().parents[1] / "requirements.lock"
# installed by venv itself, not by the project
TOOLING = {"pip", "setuptools", "wheel", "ffstwin"}


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _lock() -> dict[str, str]:
    pins = {}
    for line in LOCK.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        name, sep, version = line.partition("==")
        assert sep, f"requirements.lock: {line!r} is not name==version"
        pins[_norm(name)] = version
    return pins


def test_every_installed_distribution_is_the_locked_version():
    pins = _lock()
    installed = {_norm(d.metadata["Name"]): d.version for d in metadata.distributions()}
    off = {n: (v, pins.get(n)) for n, v in installed.items()
           if n not in TOOLING and pins.get(n) != v}  # fmt: skip
    assert not off, f"installed (version, locked) differ from requirements.lock: {off}"


def test_the_lock_covers_every_requirement_and_its_range():
    pins = _lock()
    for spec in metadata.requires("ffstwin") or []:
        req = Requirement(spec)
        name = _norm(req.name)
        assert name in pins, f"{req.name} is required but not locked"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"{req.name}=={pins[name]} is outside the required {req.specifier}"
        )


@pytest.mark.parametrize("extra", ["", "test"])
def test_every_requirement_of_the_install_is_present(extra):
    for spec in metadata.requires("ffstwin") or []:
        req = Requirement(spec)
        marker_ok = req.marker is None or req.marker.evaluate({"extra": extra})
        if marker_ok and (extra or req.marker is None):
            assert metadata.version(req.name) == _lock()[_norm(req.name)]
