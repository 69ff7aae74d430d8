"""Package list derived from the source tree (pyproject.toml holds everything else).

The design card's four top-level folders are installed inside the nava3_bt package
(nava3_bt.behaviours, nava3_bt.trees, nava3_bt.drivers, nava3_bt.sim_stubs), so nothing
generic like `drivers` lands in site-packages. Every sub-package below them is found, not
listed, so a new folder cannot be left out of the wheel.
"""

from setuptools import find_packages, setup

MAPPED_FOLDERS = ("behaviours", "trees", "drivers", "sim_stubs")

package_dir = {"nava3_bt": "nava3_bt"} | {f"nava3_bt.{f}": f for f in MAPPED_FOLDERS}
packages = ["nava3_bt", *(f"nava3_bt.{p}" for p in find_packages("nava3_bt"))]
for folder in MAPPED_FOLDERS:
    packages += [f"nava3_bt.{folder}", *(f"nava3_bt.{folder}.{p}" for p in find_packages(folder))]

setup(package_dir=package_dir, packages=packages)
