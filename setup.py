"""Wheel builds also ship the project's ``scenarios/`` and ``models/`` inside the package
(``gocfdr_des/shipped_scenarios``, ``gocfdr_des/shipped_models``), so that ``gocfdr bench``
and the co-simulation find their workloads and scenes from an installed wheel (editable
installs read the checkout's folders directly)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithScenarios(build_py):
    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        root = Path(__file__).parent
        for folder in ("scenarios", "models"):
            source = root / folder
            if source.is_dir():
                target = Path(self.build_lib) / "gocfdr_des" / f"shipped_{folder}"
                shutil.copytree(source, target, dirs_exist_ok=True)


setup(cmdclass={"build_py": BuildPyWithScenarios})
