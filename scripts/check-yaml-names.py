#!/usr/bin/python3
"""The data.yaml names avdet reads, compared with PyYAML's (which Ultralytics uses).

Usage: check-yaml-names.py DRIVER [--variants N] [--seed S] [--keep DIR] [--show N]

DRIVER is build/tests/yolo_names_driver (one path a line in, one JSON line out:
{"names": [...]} or {"error": "..."}). The script writes N seeded data.yaml
variants (flow and block lists, maps with int keys, every quoting style,
escapes, unicode, comments, anchors and aliases, tags, numbers and booleans as
names, empty names, nested structures, duplicate keys, nc: right and wrong,
odd indentation, tabs, BOMs, CRLF, long lines, then random byte edits of some)
and reads each both ways. PyYAML's reading is Ultralytics': yaml.safe_load of
the UTF-8 text, then names: as a list, or a map whose keys int() turns into
0..n-1, each name str(value), and nc: (where given) equal to len(names).

A disagreement (exit 1) is avdet reading names where PyYAML reads other names
or none. avdet refusing a file PyYAML reads is allowed; such files are counted
and the first few printed. Exit 77 (CTest's skip) where `import yaml` fails.
"""
import argparse
import json
import os
import random
import re
import subprocess
import sys
import tempfile

try:
    import yaml
except ImportError:
    print("check-yaml-names: skipped: PyYAML is not installed (Debian's python3-yaml)")
    sys.exit(77)


class Refused(Exception):
    pass


def pyyaml_names(data):
    """Ultralytics' reading of names (a list of str), or Refused."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise Refused("not UTF-8: %s" % e)
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise Refused("PyYAML: " + str(e).splitlines()[0])
    except Exception as e:  # a constructor failing: timestamp, int, bool, binary
        raise Refused("PyYAML: %s: %s" % (type(e).__name__, e))
    if not isinstance(doc, dict) or "names" not in doc:
        raise Refused("no names:")
    names = doc["names"]
    if "nc" in doc:
        try:
            if len(names) != doc["nc"]:
                raise Refused("nc: does not match")
        except TypeError:
            raise Refused("names: has no length")
    if isinstance(names, list):
        names = dict(enumerate(names))
    if not isinstance(names, dict) or not names:
        raise Refused("names: not a list or a map")
    try:
        names = {int(k): str(v) for k, v in names.items()}
    except (TypeError, ValueError, OverflowError) as e:
        raise Refused("names: a key int() refuses: %s" % e)
    if set(names) != set(range(len(names))):
        raise Refused("names: keys are not 0..n-1")
    return [names[i] for i in range(len(names))]


# ---- the variants ----

WORDS = ["car", "truck", "bus", "person", "traffic light", "motor-bike", "Fahrzeug",
         "v\u00e9hicule", "\u81ea\u884c\u8f66", "\U0001F697", "a b  c", "x_y", "ca r", "CAR"]
ODD = ["1", "007", "010", "09", "0x1F", "0o7", "0b101", "1_000", "+3", "-0", "-7", "1:30",
       "190:20:30.15", "1.5", "1.", ".5", "1e3", "1.0e+3", "1.5e-7", "1e16", "6.02e+23",
       "1_0.5", ".inf", "-.Inf", ".NaN", "-.nan", "1.0e+999", "true", "True", "yes", "No",
       "on", "OFF", "y", "n", "null", "Null", "~", "", "2020-01-01", "2020-13-45",
       "2001-12-14t21:59:43.10-05:00", "2001-12-14 21:59:43.10", "<<", "=", "a: b", "a:b",
       "a #b", "a#b", "#x", "-x", "- x", "? x", "?x", "[x]", "{x}", "a,b", "x]", "'x", '"x',
       "x'y", 'x"y', "&a", "*a", "!x", "%x", "@x", "`x", "|", ">", "x ", " x", "a\tb",
       "a\\nb", "\\", "a\\", "..." , "---", "x---", "@", "é", "\u00a0x", "x\u00a0",
       "\u2028", "\x85", "\ufeffx", "\x7f", "\x01", "\t", "a\u3000b"]


_odd_spacing = [False]  # tabs in this document's indentation and separators


def rare(rng, common, odd):
    return rng.choice(odd + common) if _odd_spacing[0] and rng.random() < 0.3 else rng.choice(common)


def _number(rng):
    form = rng.choice(["%d.%d", "%d.%de%+d", "-%d.%de-%d", "0.000%d%d", "%d_%d.5", "%d:%d", "0x%x%x", "0%o%o",
                       "%d%d", "+%d.%de+%d"])
    values = tuple(rng.choice([0, 1, 7, 12, 59, 99, 12345, 2 ** 31, 10 ** 15, 123456789012]) for _ in range(form.count("%")))
    return form % values


def name_pool(rng, n):
    out = []
    for _ in range(n):
        r = rng.random()
        if r < 0.05:  # a number in one of YAML 1.1's forms, str() as Python writes it
            out.append(_number(rng))
        else:
            out.append(rng.choice(WORDS) if r < 0.55 else rng.choice(ODD))
    if rng.random() < 0.05:
        out[rng.randrange(n)] = "".join(rng.choice("abcdefgh ") for _ in range(rng.choice([200, 5000, 70000])))
    return out


def dq(s, rng):
    out = []
    for ch in s:
        c = ord(ch)
        if ch == '"' or ch == "\\":
            out.append("\\" + ch)
        elif c < 0x20 or c == 0x7f or 0x80 <= c < 0xa0 or ch in "\u2028\u2029\ufeff":
            out.append(rng.choice(["\\x%02x" % c if c < 0x100 else "\\u%04x" % c, "\\u%04x" % c, "\\U%08x" % c]))
        elif c > 0x7f and rng.random() < 0.3:
            out.append("\\u%04x" % c if c < 0x10000 else "\\U%08x" % c)
        else:
            out.append(ch)
    body = "".join(out)
    if rng.random() < 0.08:
        body += rng.choice(["\\t", "\\n", "\\0", "\\e", "\\N", "\\_", "\\L", "\\P", "\\ ", "\\/", "\\a", "\\q", "\\x4", "\\u12"])
    return '"' + body + '"'


def render(s, rng, ctx):
    """One name as YAML: plain, quoted, tagged, folded."""
    r = rng.random()
    if r < 0.40:
        return s
    if r < 0.60:
        return "'" + s.replace("'", "''") + "'"
    if r < 0.80:
        return dq(s, rng)
    if r < 0.88:
        tag = rng.choice(["!!str", "!", "!!int", "!!float", "!!bool", "!!null", "!foo", "!<tag:yaml.org,2002:str>", "!!binary"])
        return tag + " " + rng.choice([s, "'" + s.replace("'", "''") + "'", dq(s, rng)])
    if r < 0.94 and ctx == "block":
        ind = rng.choice([2, 4])
        style = rng.choice(["|", ">", "|-", ">-", "|+", ">+", "|2", ">1"])
        return style + "\n" + " " * (ind + 2) + s + "\n"
    return rng.choice(["[%s]" % s, "{%s: 1}" % s, "- %s" % s, "%s\n  cont" % s, ""])


def document(rng):
    n = rng.choice([1, 1, 2, 3, 3, 4, 5, 8, 80])
    _odd_spacing[0] = rng.random() < 0.08
    names = name_pool(rng, n)
    if rng.random() < 0.6:  # most files of plain, distinct names
        names = [WORDS[i % len(WORDS)] + ("" if i < len(WORDS) else str(i)) for i in range(n)]
        k = rng.randrange(n)
        names[k] = rng.choice(WORDS + ODD)
    nl = "\r\n" if rng.random() < 0.1 else "\n"
    form = rng.choice(["flow", "block", "block0", "map", "flowmap", "map_odd"])
    anchors = rng.random() < 0.1
    lines = []
    if rng.random() < 0.05:
        lines.append(rng.choice(["%YAML 1.1", "%YAML 1.2", "---", "--- # doc"]))
    if rng.random() < 0.3:
        lines.append("# data.yaml " + rng.choice(["", "names: [x]", "\u00e9"]))
    if rng.random() < 0.4:
        lines += ["path: ../datasets/x", "train: images/train", "val: images/val"]
    if anchors:
        lines.append("defs: &d {a: &n0 %s, b: [&n1 %s]}" % (names[0] if names[0] else "x", WORDS[1]))
    nc = None
    if rng.random() < 0.4:
        nc = str(n) if rng.random() < 0.6 else rng.choice([str(n + 1), str(max(n - 1, 0)), "'%d'" % n, "%d.0" % n, "0x%x" % n,
                         "0%o" % n, "", "~", "[%d]" % n, "+%d" % n, "true", "%d_" % n if n > 0 else "0"])
        if rng.random() < 0.5:
            lines.append("nc: " + nc)
    key = rng.choice(["names", "names", "names", "'names'", '"names"', "? names\n", "names ", "Names", "!!str names"])
    body = []
    if form == "flow":
        items = [render(s, rng, "flow") for s in names]
        if anchors and rng.random() < 0.5:
            items[rng.randrange(n)] = rng.choice(["*n0", "*n1", "*d", "*nope"])
        sep = rng.choice([", ", ",", " , ", ",\n  ", ", # c\n  "])
        text = "[" + sep.join(items) + rng.choice(["", ",", " "]) + "]"
        head = key + ":" if not key.endswith("\n") else key + ":"
        body.append(head + rare(rng, [" ", "  ", "\n  "], ["\t"]) + text + rng.choice(["", "  # classes", " #c"]))
    elif form in ("block", "block0"):
        ind = "" if form == "block0" else rare(rng, ["  ", "  ", "    ", " "], ["\t", "  \t"])
        body.append(key + ":" + rng.choice(["", " ", " # list"]))
        for i, s in enumerate(names):
            v = render(s, rng, "block")
            if anchors and rng.random() < 0.2:
                v = rng.choice(["*n0", "*n1", "&z " + v])
            line = ind + "-" + rare(rng, [" ", " ", "  "], ["\t"]) + v
            if rng.random() < 0.1:
                line += rng.choice(["  # c", " #", "#no"])
            if rng.random() < 0.03:
                line = " " + line
            body.append(line)
            if rng.random() < 0.05:
                body.append(rng.choice(["", "# gap", ind + "  # gap"]))
    else:
        keys = list(range(n))
        if rng.random() < 0.15:
            rng.shuffle(keys)
        kforms = [str(k) for k in keys]
        if form == "map_odd":
            j = rng.randrange(n)
            kk = keys[j]
            kforms[j] = rng.choice(["'%d'" % kk, '"%d"' % kk, "0%d" % kk, "0x%x" % kk, "+%d" % kk, "%d.0" % kk,
                                    "%d_" % kk if kk else "0", "0b%s" % bin(kk)[2:], "-1", str(kk + n), str(keys[j - 1]),
                                    "true" if kk == 1 else "false" if kk == 0 else str(kk), "~", "a", "[%d]" % kk,
                                    "%d:0" % kk if kk else "0", "'%d '" % kk, "'+%d'" % kk, "'0%d'" % kk, "!!int '%d'" % kk,
                                    "? %d" % kk, "0o%d" % kk])
        if form == "flowmap":
            items = ["%s: %s" % (k, render(s, rng, "flow")) for k, s in zip(kforms, names)]
            body.append(key + ": {" + rng.choice([", ", ",", ",\n  "]).join(items) + "}")
        else:
            ind = rare(rng, ["  ", "  ", "    ", " "], ["\t"])
            body.append(key + ":")
            for k, s in zip(kforms, names):
                body.append(ind + k + ":" + rare(rng, [" ", " ", "  "], ["\t"]) + render(s, rng, "block"))
    lines += body
    if nc is not None and not any(l.startswith("nc:") for l in lines):
        lines.append("nc: " + nc)
    if rng.random() < 0.05:
        lines.append(rng.choice(["names: [other]", "names:\n  - again", "nc: 3", "x: 1", "x: 1\nx: 2",
                                 "<<: {names: [m]}", "...", "---\nnames: [second]", "[a]: b", "? [a]\n: b",
                                 "t: !foo x", "d: 2020-02-30", "v: =", "b: !!binary aGk=", "i: 0b_"]))
    if rng.random() < 0.1:
        lines.append(rng.choice(["# end", "", "   ", "\t", "..."]))
    text = nl.join(lines) + rng.choice([nl, nl, "", nl + nl])
    if rng.random() < 0.05:
        text = "\ufeff" + text
    if rng.random() < 0.03:
        text = text.replace("\n", "\r")
    data = text.encode("utf-8", "surrogatepass")
    if rng.random() < 0.25:  # byte edits
        b = bytearray(data)
        for _ in range(rng.choice([1, 1, 2, 3])):
            if not b:
                break
            at = rng.randrange(len(b) + 1)
            op = rng.random()
            if op < 0.4:
                ins = rng.choice([":", "#", "'", '"', "\t", " ", "\n", "-", "[", "]", "{", "}", ",", "&", "*", "!",
                                  "|", ">", "\\", "\x00", "\x01", "\x85", "\u2028", "\ufeff", "\r", "%", "@", "? "])
                b[at:at] = ins.encode("utf-8")
            elif op < 0.7 and at < len(b):
                del b[at]
            elif op < 0.8:
                b = b[:at]
            elif at < len(b):
                b[at] = rng.randrange(256)
        data = bytes(b)
    return data


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("driver")
    parser.add_argument("--variants", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=26)
    parser.add_argument("--keep", help="write the variants here (else a temporary folder)")
    parser.add_argument("--show", type=int, default=10, help="print this many of each kind of case")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    with tempfile.TemporaryDirectory(prefix="avdet-yaml-") as tmp:
        folder = args.keep or tmp
        os.makedirs(folder, exist_ok=True)
        paths, datas = [], []
        for i in range(args.variants):
            data = document(rng)
            path = os.path.join(folder, "v%05d.yaml" % i)
            with open(path, "wb") as f:
                f.write(data)
            paths.append(path)
            datas.append(data)
        run = subprocess.run([args.driver], input="".join(p + "\n" for p in paths), capture_output=True,
                             text=True, check=True)
        answers = [json.loads(line) for line in run.stdout.splitlines()]
        if len(answers) != len(paths):
            print("check-yaml-names: the driver answered %d of %d files" % (len(answers), len(paths)))
            return 1
        same = both_refused = 0
        disagreements, refusals = [], []
        for path, data, answer in zip(paths, datas, answers):
            try:
                reference = pyyaml_names(data)
            except Refused as e:
                reference, why = None, str(e)
            if "names" in answer:
                ours = [n.encode("latin-1").decode("utf-8", "replace") for n in answer["names"]]
                if ours == reference:
                    same += 1
                else:
                    disagreements.append((path, data, ours, reference if reference is not None else "refused: " + why))
            elif reference is None:
                both_refused += 1
            else:
                refusals.append((path, data, answer["error"], reference))
        print("check-yaml-names: %d variants (seed %d): %d read alike, %d refused by both, "
              "%d refused by avdet only (PyYAML reads them), %d disagreements"
              % (len(paths), args.seed, same, both_refused, len(refusals), len(disagreements)))
        reasons = {}
        for path, data, err, ref in refusals:
            reason = err[len(path) + 2:] if err.startswith(path + ": ") else err
            reason = re.sub(r"^line \d+(, column \d+)?: ", "", reason)
            reason = re.sub(r'"[^"]*"', '"..."', re.sub(r"names\[\d+\]", "names[k]", reason))[:110]
            reasons[reason] = reasons.get(reason, 0) + 1
        for reason, count in sorted(reasons.items(), key=lambda kv: -kv[1])[:args.show]:
            print("  %5d refused by avdet only: %s" % (count, reason))
        for path, data, err, ref in refusals[:args.show]:
            print("  refused by avdet only: %s\n    file: %r\n    PyYAML: %r\n    avdet: %s"
                  % (os.path.basename(path), data[:300], [r[:60] for r in ref[:6]], err[:300]))
        for path, data, ours, ref in disagreements[:args.show]:
            print("  DISAGREEMENT: %s\n    file: %r\n    PyYAML: %r\n    avdet: %r"
                  % (os.path.basename(path), data[:300], ref if isinstance(ref, str) else [r[:60] for r in ref[:6]],
                     [o[:60] for o in ours[:6]]))
        return 1 if disagreements else 0


if __name__ == "__main__":
    sys.exit(main())
