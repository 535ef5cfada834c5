#!/usr/bin/env bash
# Installs the Debian 12 packages avdet builds and tests with (clang and its
# runtime for the libFuzzer targets of scripts/fuzz.sh; LaTeX and poppler to
# compile and look at the .tex files it writes, scripts/check-latex.sh).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
  cmake make ninja-build lld g++ pkgconf \
  nlohmann-json3-dev libsimdjson-dev libpugixml-dev libdlib-dev libcli11-dev \
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libsndfile1-dev \
  libplplot-dev plplot-driver-cairo \
  libopencv-video-dev libopencv-videoio-dev libopencv-dnn-dev libopencv-calib3d-dev libopencv-contrib-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libyaml-dev libjemalloc-dev libjpeg62-turbo-dev libpng-dev libexif-dev \
  python3-dev pybind11-dev python3-numpy python3-yaml python3-pytest python3-pip python3-setuptools python3-wheel python3-venv \
  clang libclang-rt-14-dev \
  libtorch-dev libopenblas0-pthread \
  texlive-latex-recommended texlive-pictures poppler-utils \
  chromium fonts-dejavu-core
