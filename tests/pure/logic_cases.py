"""What the gripper logic tests share: the default configuration and its cycle, a plant
of fingers, a started logic, a motion run to its end; the properties' settings and the
strategy of valid configurations."""

from __future__ import annotations

from hypothesis import assume, settings, strategies as st

from gripper_logic import ConfigError, GripperConfig, GripperLogic, Mode
from hypothesis_profiles import examples

DT = 0.001
CFG = GripperConfig()
TOL = CFG.tolerance


class Plant:
    """Fingers that follow the commanded velocity, stopped by faces at lower and upper."""

    def __init__(self, width: float, lower: float = 0.0, upper: float = CFG.max_width) -> None:
        self.width = width
        self.lower = lower
        self.upper = upper

    def move(self, velocity: float, dt: float) -> None:
        self.width = min(self.upper, max(self.lower, self.width + velocity * dt))


def started(width: float, config: GripperConfig = CFG) -> GripperLogic:
    """An enabled logic that has seen ``width`` once."""
    logic = GripperLogic(config)
    logic.enable()
    assert logic.step(width, DT) == 0.0
    return logic


def run(logic: GripperLogic, plant: Plant, max_steps: int = 100_000, dt: float = DT) -> list[float]:
    """Step logic and plant until the motion ends; return the commanded velocities."""
    velocities = []
    for _ in range(max_steps):
        v = logic.step(plant.width, dt)
        velocities.append(v)
        plant.move(v, dt)
        if logic.get_mode() == Mode.STANDBY:
            return velocities
    raise AssertionError(f"motion did not end within {max_steps} steps: {logic.status()}")


EPS = 1e-12
SETTINGS = settings(max_examples=examples(150), deadline=None, database=None)


@st.composite
def configs(draw) -> GripperConfig:
    """Valid configurations; the times scale with the stroke so that all events happen."""
    limit = draw(st.floats(0.01, 0.2))
    max_width = draw(st.floats(0.005, 1.0)) * limit
    grip_vel = draw(st.floats(0.001, 0.1))
    stroke = max_width / grip_vel
    stall_time = draw(st.floats(0.01, 0.3)) * stroke
    try:
        return GripperConfig(
            max_width=max_width,
            grip_vel=grip_vel,
            tolerance=draw(st.floats(0.001, 0.4)) * max_width,
            stall_distance=draw(st.floats(0.01, 0.5)) * grip_vel * stall_time,
            stall_time=stall_time,
            motion_timeout=draw(st.sampled_from([0.0, 1.1, 3.0])) * stroke,
            hold_vel=draw(st.floats(0.0, 1.0)) * grip_vel,
            width_timeout=draw(st.floats(0.005, 0.3)) * stroke,
            max_width_limit=limit,
        ).validated()
    except ConfigError:
        assume(False)
        raise  # unreachable: assume(False) aborts the example
