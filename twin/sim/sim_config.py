"""The twin's rates and renderer choice (:class:`twin.sim.simulation.Simulation` runs with them). No pybullet
here: an episode's configuration, and ``finder run``'s control period, read it without the simulator."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from finder.errors import ConfigError
from finder.rates import ticks_per

RendererChoice = Literal["auto", "egl", "tiny"]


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
