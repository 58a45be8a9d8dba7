"""Packaging beside ``pyproject.toml``, which holds everything else.

The library lives under ``src/``; the checkout's top-level ``data/``, ``studies/`` and
``campaigns/`` folders ship inside it as the packages ``exleaf.data``, ``exleaf.studies`` and
``exleaf.campaigns`` (their subfolders as subpackages, their files as package data), so a wheel
carries the springs, rig records, descriptions, examples, study scripts and campaign files that
``exleaf.paths`` reads through ``importlib.resources``.  The package list is computed here
because ``pyproject.toml`` cannot add mapped folders to a ``find`` directive.
"""

from pathlib import Path

from setuptools import find_packages, setup

#: Package name -> top-level folder of the checkout.
SHIPPED = {"exleaf.data": "data", "exleaf.studies": "studies", "exleaf.campaigns": "campaigns"}
#: The kinds of file that ship from those folders (their .py files ship as modules).
SHIPPED_FILES = ["*.json", "*.csv", "*.md", "*.toml"]


def shipped_packages() -> list[str]:
    """The shipped folders and every subfolder in them, as package names."""
    here = Path(__file__).parent
    names = []
    for package, folder in SHIPPED.items():
        names.append(package)
        names += [
            f"{package}.{'.'.join(d.relative_to(here / folder).parts)}"
            for d in sorted((here / folder).rglob("*"))
            if d.is_dir() and not any(p.startswith(("_", ".")) for p in d.relative_to(here).parts)
        ]
    return names


shipped = shipped_packages()
setup(
    packages=find_packages("src") + shipped,
    package_dir={"": "src", **SHIPPED},
    package_data={"exleaf": ["py.typed"], **{p: SHIPPED_FILES for p in shipped}},
)
