"""Paths to the data shipped with the package (URDFs, motor specs): the one place they are computed.

In a source checkout (and an editable install) the data is the repository's ``models/`` folder beside
the package. A built wheel carries a copy of it inside the package as ``robowalk_pin/_models/``
(``setup.py`` copies it at build time), which is used when present.
"""

from pathlib import Path

__all__ = ["MODELS_DIR", "MOTORS_DIR", "URDF_DIR"]

_PACKAGE = Path(__file__).resolve().parent
_IN_WHEEL = _PACKAGE / "_models"

#: The shipped data: ``urdf/`` (the checked-in URDFs) and ``motors/`` (motor specifications).
MODELS_DIR: Path = _IN_WHEEL if _IN_WHEEL.is_dir() else _PACKAGE.parent / "models"
#: The checked-in URDFs (``human_sagittal.urdf``, ``robowalk.urdf``, ``human_robowalk.urdf``).
URDF_DIR: Path = MODELS_DIR / "urdf"
#: Motor + gearbox specifications (TOML), e.g. the example of ``robowalk motor``.
MOTORS_DIR: Path = MODELS_DIR / "motors"
