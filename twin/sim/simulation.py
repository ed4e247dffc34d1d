"""A PyBullet physics client with separate physics and control rates.

Every twin component receives the ``Simulation`` (or its ``client_id``) explicitly: several
simulations can live in one process (one DIRECT client each), nothing is global.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import TracebackType

import pybullet as pb

from finder.errors import ConfigError
from finder.rates import ticks_per
from twin.sim.rendering import Renderer, RendererChoice, select_renderer


@dataclass(frozen=True)
class SimConfig:
    """Rates of the twin. The control period must be a whole number of physics steps."""

    physics_hz: float = 240.0
    control_hz: float = 10.0
    gravity_mps2: float = 9.81
    solver_iterations: int = 50
    renderer: RendererChoice = "auto"

    def __post_init__(self) -> None:
        if self.physics_hz <= 0.0 or self.control_hz <= 0.0:
            raise ConfigError(f"rates must be positive, got physics {self.physics_hz} Hz, control {self.control_hz} Hz")
        if ticks_per(self.physics_hz, self.control_hz) is None:
            raise ConfigError(
                f"control period must be a whole number of physics steps: "
                f"physics_hz {self.physics_hz} / control_hz {self.control_hz} = {self.physics_hz / self.control_hz:g}"
            )

    @property
    def physics_dt_s(self) -> float:
        return 1.0 / self.physics_hz

    @property
    def control_dt_s(self) -> float:
        return 1.0 / self.control_hz

    @property
    def substeps_per_control(self) -> int:
        return round(self.physics_hz / self.control_hz)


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
