"""Shared fixtures for the executor tests: a small two-door world and the robot parameters."""

from __future__ import annotations

import pytest
from executor_worlds import two_door_world

from ark.params import RobotParams, load
from ark.world.model import World


@pytest.fixture(scope="session")
def params() -> RobotParams:
    return load()


@pytest.fixture(scope="session")
def world() -> World:
    return two_door_world()
