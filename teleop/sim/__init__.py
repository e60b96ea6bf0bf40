"""The simulated cell: the MJCF models, the arm's kinematic model, the MuJoCo cell and suction."""

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from teleop.sim.arm_model import ArmModel
    from teleop.sim.cell import Cell
    from teleop.sim.suction import SuctionConfig, SuctionResult

_LAZY: dict[str, str] = {
    "ArmModel": "teleop.sim.arm_model",
    "Cell": "teleop.sim.cell",
    "SuctionConfig": "teleop.sim.suction",
    "SuctionResult": "teleop.sim.suction",
}
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(_LAZY[name]), name)
    globals()[name] = value  # once imported, a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


__all__ = ["ArmModel", "Cell", "SuctionConfig", "SuctionResult"]
