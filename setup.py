"""Build hook: a wheel carries the repository's ``models/`` (URDFs, motor specs) as ``robowalk_pin/_models``.

Everything else is in ``pyproject.toml``. ``robowalk_pin/_paths.py`` uses ``_models`` when it is
there (an installed wheel) and ``models/`` beside the package otherwise (a checkout, an editable install).
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

MODELS = Path(__file__).resolve().parent / "models"


class BuildWithModels(build_py):
    """``build_py`` that also copies ``models/`` into the built package as ``robowalk_pin/_models``."""

    def run(self):
        """Build the package, then add the shipped data."""
        super().run()
        if not self.editable_mode:
            target = Path(self.build_lib) / "robowalk_pin" / "_models"
            shutil.copytree(MODELS, target, dirs_exist_ok=True, ignore=shutil.ignore_patterns("__pycache__"))


setup(cmdclass={"build_py": BuildWithModels})
