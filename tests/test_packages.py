"""Package-level contracts (DESIGN §2, §5): re-exports that exist, arrows that only point down."""

import importlib
import subprocess
import sys

import pytest


@pytest.mark.parametrize("package", ["glove", "spotting", "teleop"])
def test_every_name_in_all_is_really_exported(package):
    mod = importlib.import_module(package)
    missing = [name for name in mod.__all__ if not hasattr(mod, name)]
    assert missing == []
    assert len(set(mod.__all__)) == len(mod.__all__)


@pytest.mark.parametrize(
    "package, forbidden",
    [
        ("glove", ("spotting", "teleop", "mujoco", "mink", "rerun")),
        ("spotting", ("teleop", "mujoco", "mink", "rerun")),
        ("teleop", ("mujoco", "mink", "rerun")),  # teleop may use them, but only on first use
    ],
)
def test_importing_a_package_does_not_pull_in_the_stages_above_it(package, forbidden):
    code = f"import sys, {package}; print(' '.join(m for m in {forbidden!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_a_lazy_teleop_name_resolves_to_the_class_of_its_module():
    import teleop
    from teleop.control.controller import JogController

    assert teleop.JogController is JogController
    with pytest.raises(AttributeError, match="no attribute 'Nope'"):
        _ = teleop.Nope
