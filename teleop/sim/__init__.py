"""The simulated cell: the MJCF models, the arm's kinematic model, the MuJoCo cell and suction."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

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


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


__all__ = ["ArmModel", "Cell", "SuctionConfig", "SuctionResult"]
