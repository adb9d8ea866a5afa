"""Files in and out: tables, OpenSim storage and XML, TOML, URDF text, force plates, report folders.

No Pinocchio and no dynamics here (the bottom layer above :mod:`robowalk_pin.errors` and
:mod:`robowalk_pin.conventions`); every writer is atomic (:mod:`robowalk_pin.io.atomic`).
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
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

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "atomic_path": ".atomic",
    "atomic_write_bytes": ".atomic",
    "atomic_write_lines": ".atomic",
    "atomic_write_text": ".atomic",
    "CSV_SUFFIXES": ".csv_table",
    "read_csv_table": ".csv_table",
    "write_csv": ".csv_table",
    "DEFAULT_BODIES": ".external_loads",
    "ExternalForce": ".external_loads",
    "ExternalLoads": ".external_loads",
    "read_external_loads": ".external_loads",
    "write_external_loads": ".external_loads",
    "MIN_VERTICAL_FORCE": ".force_plates",
    "ForcePlateData": ".force_plates",
    "plate_columns": ".force_plates",
    "read_force_plates": ".force_plates",
    "write_force_plates": ".force_plates",
    "body_wrenches": ".plate_wrenches",
    "ground_wrenches": ".plate_wrenches",
    "MARKER": ".report_dir",
    "check_report_dir": ".report_dir",
    "is_report_dir": ".report_dir",
    "mark_report_dir": ".report_dir",
    "prepare_report_dir": ".report_dir",
    "STORAGE_SUFFIXES": ".storage",
    "read_storage": ".storage",
    "read_table": ".storage",
    "write_storage": ".storage",
    "Table": ".table",
    "built_from": ".toml_file",
    "check_float_range": ".toml_file",
    "key_line": ".toml_file",
    "located": ".toml_file",
    "read_toml": ".toml_file",
    "check_urdf": ".urdf_check",
    "COLORS": ".urdf_xml",
    "add_frame": ".urdf_xml",
    "add_inertia_tensor": ".urdf_xml",
    "add_inertial": ".urdf_xml",
    "add_joint": ".urdf_xml",
    "add_materials": ".urdf_xml",
    "add_visual": ".urdf_xml",
    "fmt": ".urdf_xml",
    "vec": ".urdf_xml",
    "XmlDocument": ".xml_file",
    "parse_xml": ".xml_file",
    "read_xml": ".xml_file",
}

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

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
