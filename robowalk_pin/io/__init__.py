"""Files in and out: tables, OpenSim storage and XML, TOML, URDF text, force plates, report folders.

No Pinocchio and no dynamics here (the bottom layer above :mod:`robowalk_pin.errors` and
:mod:`robowalk_pin.conventions`); every writer is atomic (:mod:`robowalk_pin.io.atomic`).
"""

from .atomic import atomic_path, atomic_write_bytes, atomic_write_lines, atomic_write_text
from .csv_table import CSV_SUFFIXES, read_csv_table, write_csv
from .external_loads import DEFAULT_BODIES, ExternalForce, ExternalLoads, read_external_loads, write_external_loads
from .force_plates import MIN_VERTICAL_FORCE, ForcePlateData, plate_columns, read_force_plates, write_force_plates
from .plate_wrenches import body_wrenches, ground_wrenches
from .report_dir import MARKER, check_report_dir, is_report_dir, mark_report_dir, prepare_report_dir
from .storage import STORAGE_SUFFIXES, read_storage, read_table, write_storage
from .table import Table
from .toml_file import built_from, check_float_range, key_line, located, read_toml
from .urdf_check import check_urdf
from .urdf_xml import (
    COLORS,
    add_frame,
    add_inertia_tensor,
    add_inertial,
    add_joint,
    add_materials,
    add_visual,
    fmt,
    vec,
)
from .xml_file import XmlDocument, parse_xml, read_xml

__all__ = [
    "COLORS",
    "CSV_SUFFIXES",
    "DEFAULT_BODIES",
    "ExternalForce",
    "ExternalLoads",
    "ForcePlateData",
    "MARKER",
    "MIN_VERTICAL_FORCE",
    "STORAGE_SUFFIXES",
    "Table",
    "XmlDocument",
    "add_frame",
    "add_inertia_tensor",
    "add_inertial",
    "add_joint",
    "add_materials",
    "add_visual",
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_lines",
    "atomic_write_text",
    "body_wrenches",
    "built_from",
    "check_float_range",
    "check_report_dir",
    "check_urdf",
    "fmt",
    "ground_wrenches",
    "is_report_dir",
    "key_line",
    "located",
    "mark_report_dir",
    "parse_xml",
    "plate_columns",
    "prepare_report_dir",
    "read_csv_table",
    "read_external_loads",
    "read_force_plates",
    "read_storage",
    "read_table",
    "read_toml",
    "read_xml",
    "vec",
    "write_csv",
    "write_external_loads",
    "write_force_plates",
    "write_storage",
]
