#!/usr/bin/python3
"""Puts the benchmark tables into docs/performance.md.

Each benchmark script writes its table, with a line naming the machine and
its load during the run, to results/bench/tables/NAME.md. In
docs/performance.md a table sits between the markers

    <!-- bench:NAME (written by bench/update_docs.py from COMMAND) -->
    ...
    <!-- /bench:NAME -->

and this script replaces what is between them with the table file. Tables
whose file is missing are left as they are and listed.

    /usr/bin/python3 bench/update_docs.py [--check]

--check: exit 1 when a table in the document differs from its file (no write).
"""
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DOC = os.path.join(ROOT, "docs", "performance.md")
TABLES = os.path.join(ROOT, "results", "bench", "tables")
BLOCK = re.compile(r"(<!-- bench:(?P<name>[a-z_]+)[^>]*-->\n)(?P<body>.*?)(<!-- /bench:(?P=name) -->)", re.S)


def machine_line(load_start, load_end):
    """One line naming the machine and its load, for the benchmark scripts."""
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"Machine: {os.cpu_count()} cores ({cpu}), load average {load_start} at the start and "
            f"{load_end} at the end of the run (the machine is shared with other builds and tests).")


def load_average():
    return open("/proc/loadavg").read().split()[0]


def main():
    check = "--check" in sys.argv[1:]
    text = open(DOC).read()
    missing, changed = [], []

    def replace(m):
        path = os.path.join(TABLES, m.group("name") + ".md")
        if not os.path.exists(path):
            missing.append(m.group("name"))
            return m.group(0)
        body = open(path).read()
        if not body.endswith("\n"):
            body += "\n"
        if body != m.group("body"):
            changed.append(m.group("name"))
        return m.group(1) + body + m.group(4)

    new = BLOCK.sub(replace, text)
    for name in missing:
        print(f"update_docs: {name}: no results/bench/tables/{name}.md (run its benchmark), left as it is")
    if check:
        for name in changed:
            print(f"update_docs: {name}: the document differs from results/bench/tables/{name}.md")
        sys.exit(1 if changed else 0)
    if new != text:
        tmp = DOC + ".tmp"
        open(tmp, "w").write(new)
        os.replace(tmp, DOC)
    print(f"update_docs: {len(changed)} table(s) rewritten: {', '.join(changed) or '-'}")


if __name__ == "__main__":
    main()
