#!/usr/bin/env python3
"""Checks the #include lines of src/avdet/ against the layer rules of ARCHITECTURE.md.

Each layer (a folder of src/) may include the avdet layers and the outside
headers listed for it below; the C++ and C standard headers (<vector>,
<cstdio>) are allowed everywhere. Some outside headers are allowed in .cc
files only, so that they do not leak into every includer, and some only in
named files. Prints each forbidden include as FILE:LINE: message and exits 1
when there is one. Usage: scripts/check-includes.py [DIR]   (default: src/avdet)
"""
import re
import sys
from pathlib import Path

POSIX = {"unistd.h", "fcntl.h", "signal.h", "pthread.h", "dlfcn.h", "fnmatch.h", "sys"}

# layer: (avdet layers it may include, outside headers anywhere, outside headers in .cc only)
RULES = {
    "core": ({"core"}, set(), {"fnmatch.h"}),
    "metrics": ({"core", "metrics"}, set(), {"dlib"}),
    "io": ({"core", "io"}, {"nlohmann"},
           {"pugixml.hpp", "yaml.h", "jpeglib.h", "jerror.h", "png.h", "libexif", "sndfile.h"} | POSIX),
    "audio": ({"core", "io", "audio"}, {"opencv2"}, set()),
    "baselines": ({"core", "io", "baselines"}, {"opencv2"}, {"nlohmann"}),
    "synth": ({"core", "io", "synth"}, {"opencv2"}, {"nlohmann"}),
    "report": ({"core", "io", "metrics", "report", "pipelines"}, {"nlohmann"}, {"plplot"} | POSIX),
    "pipelines": ({"core", "io", "metrics", "report", "pipelines", "audio", "baselines", "synth", "models"},
                  set(), {"nlohmann"}),
    "models": ({"core", "io", "metrics", "audio", "baselines", "models"}, {"opencv2"}, {"nlohmann"}),
    "cli": ({"core", "io", "metrics", "report", "pipelines", "audio", "baselines", "synth", "models", "cli"},
            {"CLI"}, POSIX | {"malloc.h"}),
}

# Outside headers a layer allows in these files only (paths relative to
# src/avdet/): OpenCV and libsndfile stay out of the io/ that scoring links, and
# simdjson out of every header but the two internal ones of the JSON readers.
ONLY_IN = {
    ("io", "opencv2"): {"io/image_decode.h", "io/image_decode.cc"},
    ("io", "sndfile.h"): {"io/audio_file.cc"},
    ("io", "simdjson.h"): {"io/json_input.h", "io/json_input.cc", "io/mapped_file.h", "io/mapped_file.cc",
                           "io/coco_reader.cc", "io/yolo_predictions.cc"},
    ("report", "plplot"): {"report/plot.cc"},
    # The qualitative figure reads images and draws with OpenCV; the report page cuts its cells out.
    ("pipelines", "opencv2"): {"pipelines/draw.cc", "pipelines/report_page.cc"},
    # libtorch: the networks' internal header and the models' own .cc files.
    ("models", "torch"): {"models/teacher_net.h", "models/teacher.cc", "models/student_net.h", "models/student.cc",
                          "models/torch_util.h", "models/torch_util.cc"},
}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def root_of(header):
    """The first path component, or the whole name: "opencv2", "png.h"."""
    return header.split("/", 1)[0]


def standard(header):
    # <vector>, <cstdio>, <string_view>: no extension and no folder.
    return "/" not in header and "." not in header


def check(src):
    problems = []
    for path in sorted(src.rglob("*")):
        if path.suffix not in {".h", ".cc", ".in"} or not path.is_file():
            continue
        rel = path.relative_to(src).as_posix()
        layer = rel.split("/", 1)[0]
        if layer not in RULES:
            problems.append(f"{path}: no rule for the layer '{layer}' (add it to scripts/check-includes.py)")
            continue
        layers, anywhere, cc_only = RULES[layer]
        is_cc = path.suffix != ".h"
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            header = m.group(2)
            if header.startswith("avdet/"):
                target = header.split("/")[1]
                if target not in layers:
                    problems.append(f"{path}:{number}: {layer}/ may not include {header} "
                                    f"(it may include {', '.join(sorted(layers))})")
                continue
            if standard(header):
                continue
            name = root_of(header)
            only = ONLY_IN.get((layer, name))
            if only is not None:
                if rel not in only:
                    problems.append(f"{path}:{number}: <{header}> belongs in {', '.join(sorted(only))} only")
                continue
            if name in anywhere:
                continue
            if name in cc_only:
                if not is_cc:
                    problems.append(f"{path}:{number}: <{header}> is allowed in {layer}/*.cc only, not in a header")
                continue
            problems.append(f"{path}:{number}: {layer}/ may not include <{header}>")
    return problems


def main():
    src = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "src" / "avdet")
    problems = check(src)
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} forbidden include(s); the rules are in ARCHITECTURE.md", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
