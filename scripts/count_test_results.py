#!/usr/bin/env python3
"""Prints 'N passed, N failed, N skipped' over all JUnit XML files under a folder."""
import glob
import os
import sys
import xml.etree.ElementTree as ET

root = sys.argv[1]
passed = failed = skipped = 0
for path in glob.glob(os.path.join(root, "**", "*.xml"), recursive=True):
    try:
        tree = ET.parse(path)
    except ET.ParseError as e:
        print(f"unreadable test result {path}: {e}")
        failed += 1
        continue
    for case in tree.iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
        elif case.find("skipped") is not None:
            skipped += 1
        else:
            passed += 1
print(f"tests: {passed} passed, {failed} failed, {skipped} skipped")
sys.exit(1 if failed or passed == 0 else 0)
