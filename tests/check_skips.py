#!/usr/bin/env python3
"""Fails when ctest skipped a test that is not on tests/skip_allowlist.txt (used by ./test.sh when CI=true).

  tests/check_skips.py JUNIT.xml [ALLOWLIST]

JUNIT.xml is ctest's --output-junit report. Prints every skipped test with its reason (the
"[  SKIPPED ]" line gtest printed), then exits 1 if any is not allow-listed (an allow-list entry that names no
test of this run is reported as a warning).
"""
import os
import re
import sys
import xml.etree.ElementTree as ET


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    junit = sys.argv[1]
    allow_path = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "skip_allowlist.txt")
    allowed = {}
    with open(allow_path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            name, _, reason = line.partition(" ")
            if not reason.strip():
                print(f"check_skips: {allow_path}: '{name}' has no reason", file=sys.stderr)
                return 2
            allowed[name] = reason.strip()
    root = ET.parse(junit).getroot()
    names, skipped = set(), []
    for case in root.iter("testcase"):
        name = case.get("name", "")
        names.add(name)
        out = case.findtext("system-out") or ""
        if case.find("skipped") is not None or case.get("status") in ("notrun", "disabled"):
            why = re.findall(r"^.*(?:Skipped|SKIPPED).*$", out, re.M)
            msg = case.find("skipped").get("message", "") if case.find("skipped") is not None else ""
            skipped.append((name, (msg + " " + " | ".join(why[-2:])).strip()))
    bad = [(n, why) for n, why in skipped if n not in allowed]
    for n, why in skipped:
        print(f"check_skips: {'allowed' if n in allowed else 'NOT ALLOWED'}: {n}: {why[:300]}")
    stale = [n for n in allowed if n not in names]
    for n in stale:  # a warning only: some tests exist in one preset only (benchmarks)
        print(f"check_skips: warning: allow-list entry names no test of this run: {n}")
    print(f"check_skips: {len(names)} tests, {len(skipped)} skipped, {len(bad)} not allowed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
