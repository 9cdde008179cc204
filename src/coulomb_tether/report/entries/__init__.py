"""Modules that register report entries; add a capability by adding its module name."""

import importlib

MODULES = [
    "radial",
    "chapter5",
    "freespace",
    "electrostatics",
    "reconfiguration",
    "reconfiguration_studies",
    "outofplane",
    "sweeps",
]


def load_all():
    for name in MODULES:
        importlib.import_module(f"{__name__}.{name}")
