"""Test helpers shared across the test folders (data builders); fixtures live in conftest.py."""
