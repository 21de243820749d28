#!/usr/bin/python3
"""Runs a check command and writes its outcome as a one-test JUnit file that catkin_test_results counts.

Usage: scripts/junit_check.py NAME RESULT.xml -- COMMAND [ARG...]

The command's output is printed as it is and, when it fails, kept (its last lines) as the failure's text, so
`catkin_test_results --verbose` shows why.  Exits with the command's status (127 when it cannot be started).
"""
import os
import subprocess
import sys
import time
from xml.sax.saxutils import quoteattr, escape

KEPT_LINES = 200  # of a failing check's output, in the result file


def main(argv):
    if len(argv) < 5 or argv[3] != "--":
        sys.stderr.write(__doc__)
        return 2
    name, result, command = argv[1], argv[2], argv[4:]
    start = time.monotonic()
    try:
        proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, check=False)
        output, status = proc.stdout.decode("utf-8", "replace"), proc.returncode
    except OSError as err:
        output, status = "cannot run %s: %s\n" % (command[0], err), 127
    elapsed = time.monotonic() - start
    sys.stdout.write(output)
    sys.stdout.flush()

    failure = ""
    if status != 0:
        tail = "\n".join(output.splitlines()[-KEPT_LINES:])
        failure = '\n    <failure message=%s type="failure">%s</failure>' % (
            quoteattr("%s exited with status %d" % (" ".join(command), status)), escape(tail))
    os.makedirs(os.path.dirname(os.path.abspath(result)), exist_ok=True)
    with open(result, "w", encoding="utf-8") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        f.write('<testsuite name=%s tests="1" errors="0" failures="%d" skipped="0" time="%.3f">\n' %
                (quoteattr(name), 1 if status != 0 else 0, elapsed))
        f.write('  <testcase classname="snake_checks" name=%s time="%.3f">%s\n  </testcase>\n' %
                (quoteattr(name), elapsed, failure))
        f.write("</testsuite>\n")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
