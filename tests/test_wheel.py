"""A regular (non-editable) install works: the wheel carries every package and data file.

The editable install that setup.sh makes hides a package the wheel leaves out, so this test
builds the wheel, installs it into a fresh venv (no network: the project venv's
dependencies are reused through a .pth file; its editable finder is not, since .pth files
are only read in site directories) and runs the CLI from outside the repository.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from pathlib import Path

import pytest

# Both build into the checkout's build/ and egg-info: one worker runs them, in turn.
pytestmark = pytest.mark.xdist_group("wheel-build")

ROOT = Path(__file__).resolve().parents[1]
DATA_FILES = (
    "sim_stubs/worlds/office.yaml",
    "bench/suites/office.yaml",
    "bench/suites/ithor.yaml",
    "drivers/robots/realman-can.yaml",
    "drivers/robots/go2.yaml",
    "drivers/protocols/agilex_v2.dbc",
    "models/object_knowledge.yaml",
)


def _source_packages() -> set[str]:
    """Every package of the source tree, as the installed dotted name."""
    found = {
        ".".join(("nava3_bt", *init.parent.relative_to(ROOT / "nava3_bt").parts))
        for init in (ROOT / "nava3_bt").rglob("__init__.py")
    }
    for folder in ("behaviours", "trees", "drivers", "sim_stubs"):
        for init in (ROOT / folder).rglob("__init__.py"):
            found.add(".".join(("nava3_bt", *init.parent.relative_to(ROOT).parts)))
    return found


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(out), str(ROOT)],
        check=True, cwd=out, capture_output=True,
    )  # fmt: skip
    (found,) = out.glob("nava3_bt-*.whl")
    return found


def test_wheel_carries_every_package_and_data_file(wheel: Path) -> None:
    names = zipfile.ZipFile(wheel).namelist()
    packages = {n.rsplit("/", 1)[0].replace("/", ".") for n in names if n.endswith("/__init__.py")}
    assert _source_packages() <= packages, sorted(_source_packages() - packages)
    for data in DATA_FILES:
        assert f"nava3_bt/{data}" in names, data


def test_sdist_carries_the_data_files(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "build", "--sdist", "--no-isolation", "--outdir", str(tmp_path),
         str(ROOT)],
        check=True, capture_output=True, cwd=tmp_path,
    )  # fmt: skip
    (sdist,) = tmp_path.glob("nava3_bt-*.tar.gz")
    with tarfile.open(sdist) as archive:
        names = {n.split("/", 1)[1] for n in archive.getnames() if "/" in n}
    # In the sdist the files sit in their source folders (the design card's layout).
    for data in DATA_FILES:
        source = data if data.split("/")[0] in ("sim_stubs", "drivers") else f"nava3_bt/{data}"
        assert source in names, source
    assert {"setup.py", "pyproject.toml", "README.md"} <= names


def test_the_installed_wheel_runs_the_cli_and_a_mission(wheel: Path, tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True,
    ).stdout.strip()  # fmt: skip
    # The project venv's dependencies, after the new venv's own site-packages.
    Path(site, "project_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps",
         "--no-index", "-q", str(wheel)],
        check=True, capture_output=True,
    )  # fmt: skip
    nava3 = venv / "bin" / "nava3"
    env = {**os.environ, "PYTHONPATH": ""}

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(nava3), *args], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
        )

    where = subprocess.run(
        [str(python), "-c", "import nava3_bt.cli, nava3_bt.visualisation; print(nava3_bt.__file__)"],
        cwd=tmp_path, env=env, capture_output=True, text=True,
    )  # fmt: skip
    assert where.returncode == 0, where.stderr
    assert where.stdout.strip().startswith(site), where.stdout  # the wheel, not the checkout

    helped = run("--help")
    assert helped.returncode == 0 and "run" in helped.stdout, helped.stderr
    xml = run("tree", "show", "--format", "btcpp-xml")
    assert xml.returncode == 0 and "<root" in xml.stdout, xml.stderr
    mission = run("run", "--world", "office", "--instruction", "I want a cup of coffee", "--json")
    assert mission.returncode == 0, mission.stderr[-2000:]
    report = json.loads(mission.stdout.strip().splitlines()[-1])
    assert report["success"] and report["target_object"] == "coffee machine"
