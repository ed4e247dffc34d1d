"""ROS 2 domains for the tests that run real DDS: each test its own, so parallel workers never cross."""

from __future__ import annotations

import os

SLOTS = 10  # domains per pytest-xdist worker


def private_domain(slot: int) -> str:
    """A ROS_DOMAIN_ID distinct per xdist worker and per ``slot`` (0-9), within 1-101: above 101 a domain's
    ports can fall among Linux's ephemeral ports."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw")
    index = int(worker) if worker.isdigit() else 0
    return str(1 + (index * SLOTS + slot) % 100)
