"""The simulated cell: the MJCF models, the arm's kinematic model, the MuJoCo cell and suction."""

from teleop.sim.arm_model import ArmModel
from teleop.sim.cell import Cell
from teleop.sim.suction import SuctionConfig, SuctionResult

__all__ = ["ArmModel", "Cell", "SuctionConfig", "SuctionResult"]
