#!/usr/bin/env python3
"""Every subcommand `mpuface --help` lists has a row in README.md's command table.

    readme_commands_test.py MPUFACE README.md
"""
import re
import subprocess
import sys


def main(binary, readme):
    text = subprocess.run([binary, "--help"], capture_output=True, text=True, check=True).stdout
    listed = text.split("Subcommands:", 1)[1]
    commands = re.findall(r"^  ([a-z]+) ", listed, flags=re.M)
    table = open(readme, encoding="utf-8").read()
    missing = [c for c in commands if f"| `mpuface {c}" not in table]
    if not commands:
        sys.exit("no subcommands found in `mpuface --help`")
    if missing:
        sys.exit(f"README.md's command table lacks: {', '.join(missing)}")
    print(f"{len(commands)} subcommands, each in README.md's table")


if __name__ == "__main__":
    main(*sys.argv[1:])
