"""Builds avdet._avdet with the project's CMake and packages it.

The extension is the CMake target _avdet (python/CMakeLists.txt), linked
statically against the avdet libraries. By default a fresh CMake build of
the repository (tests and benchmarks off) is made in setuptools' build_temp;
AVDET_CMAKE_BUILD_DIR names an existing, configured build tree to build the
target in instead (e.g. the repository's build/, which makes a wheel in
seconds). AVDET_PYTHON_BUILD_BASE moves setuptools' own build folder out of
the source tree.
"""

import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.environ.get("AVDET_CMAKE_BUILD_DIR")
        jobs = str(os.cpu_count() or 1)
        if build_dir:
            build_dir = os.path.abspath(build_dir)
        else:
            build_dir = os.path.join(os.path.abspath(self.build_temp), "cmake")
            subprocess.check_call([
                "cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                "-DAVDET_BUILD_TESTS=OFF", "-DAVDET_BUILD_BENCHMARKS=OFF", "-DAVDET_PYTHON=ON",
                f"-DPython3_EXECUTABLE={sys.executable}",
            ])
        subprocess.check_call(["cmake", "--build", build_dir, "--target", "_avdet", "-j", jobs])
        built = glob.glob(os.path.join(build_dir, "python", "avdet", "_avdet*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one _avdet module in {build_dir}/python/avdet, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)


build_base = os.environ.get("AVDET_PYTHON_BUILD_BASE")
options = {}
if build_base:
    options = {"build": {"build_base": build_base}, "egg_info": {"egg_base": build_base}}

setup(
    ext_modules=[Extension("avdet._avdet", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options=options,
)
