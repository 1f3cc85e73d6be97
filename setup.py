"""Wheel builds also ship the project's ``scenarios/`` inside the package, so that
``gocfdr bench`` finds its workloads from an installed wheel (editable installs read the
checkout's folder directly)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithScenarios(build_py):
    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        source = Path(__file__).parent / "scenarios"
        target = Path(self.build_lib) / "gocfdr_des" / "shipped_scenarios"
        if source.is_dir():
            shutil.copytree(source, target, dirs_exist_ok=True)


setup(cmdclass={"build_py": BuildPyWithScenarios})
