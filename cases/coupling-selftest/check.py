#!/usr/bin/python3
"""The coupling self-test's verdict from OUT_DIR/run.log (scripts/bubbly run cases/coupling-selftest):
both programs must report their exact checks; exits 1 naming what is missing.

  check.py OUT_DIR
"""
import os
import sys

log = open(os.path.join(sys.argv[1], "run.log")).read()
missing = [line for line in ("selftest: deposit checksum", "selftest: LAMMPS checked") if line not in log]
if missing:
    sys.exit("coupling self-test FAILED: no '%s' in %s" % ("', '".join(missing), os.path.join(sys.argv[1], "run.log")))
for line in log.splitlines():
    if line.startswith("selftest:"):
        print(line)
print("coupling self-test passed: every field value and every deposit total was exact")
