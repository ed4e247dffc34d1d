"""A PyBullet physics client with separate physics and control rates.

Every twin component receives the ``Simulation`` (or its ``client_id``) explicitly: several
simulations can live in one process (one DIRECT client each), nothing is global.
"""

from __future__ import annotations

from types import TracebackType

import pybullet as pb

from twin.sim.rendering import Renderer, select_renderer
from twin.sim.sim_config import SimConfig


class Simulation:
    """Owns one PyBullet DIRECT client, the simulated clock and the off-screen renderer."""

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = config or SimConfig()
        self.client_id: int = pb.connect(pb.DIRECT)
        pb.resetSimulation(physicsClientId=self.client_id)
        pb.setGravity(0.0, 0.0, -self.config.gravity_mps2, physicsClientId=self.client_id)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.config.physics_dt_s,
            numSolverIterations=self.config.solver_iterations,
            physicsClientId=self.client_id,
        )
        self.renderer: Renderer = select_renderer(self.client_id, self.config.renderer)
        self._physics_steps = 0
        self._connected = True

    @property
    def time_s(self) -> float:
        """Simulated time since creation."""
        return self._physics_steps * self.config.physics_dt_s

    @property
    def physics_steps(self) -> int:
        return self._physics_steps

    def step_physics(self, n_steps: int = 1) -> None:
        for _ in range(n_steps):
            pb.stepSimulation(physicsClientId=self.client_id)
        self._physics_steps += n_steps

    def close(self) -> None:
        """Disconnect; safe to call more than once."""
        if self._connected:
            self.renderer.unload(self.client_id)
            pb.disconnect(physicsClientId=self.client_id)
            self._connected = False

    def __enter__(self) -> Simulation:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
