"""The MJCF files of the cell, installed as the package data ``teleop.models`` (no Python logic)."""
