"""Builds hmps._hmps with the project's CMake for pip (pyproject.toml); nothing is downloaded.

HMPS_CMAKE_BUILD_DIR names the CMake build folder to use (default build/pip, a fresh build of
the libraries: minutes on two cores); an existing configured build folder only relinks.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        src = Path(__file__).resolve().parent
        build = Path(os.environ.get("HMPS_CMAKE_BUILD_DIR", src / "build" / "pip")).resolve()
        # a virtual environment's interpreter is its base one: build for that (same ABI)
        python = getattr(sys, "_base_executable", sys.executable)
        subprocess.check_call(["cmake", "-S", str(src), "-B", str(build),
                               "-DCMAKE_BUILD_TYPE=Release", "-DHMPS_PYTHON=ON",
                               f"-DPython_EXECUTABLE={python}"])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "hmps_python",
                               "-j", str(os.cpu_count() or 2)])
        built = sorted((build / "python" / "hmps").glob("_hmps*.so"))
        if not built:
            raise RuntimeError(f"the CMake build in {build} made no _hmps module")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], target)


setup(ext_modules=[CMakeExtension("hmps._hmps")], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": "build/setuptools"}})
