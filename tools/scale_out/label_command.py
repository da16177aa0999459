# SPDX-License-Identifier: GPL-3.0-or-later
"""What the scale-out benchmarks share: the machine's load line and the split of an
`sml label` option string into the program's global options and the command's."""
import shlex
import subprocess


def uptime():
    """The load averages, to print beside every figure (the machine is shared)."""
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def split_options(options):
    """(global, label) words of an option string: `--threads N` goes before the command, the rest after it."""
    words = shlex.split(options) if isinstance(options, str) else list(options)
    global_args, label_args, i = [], [], 0
    while i < len(words):
        if words[i] == "--threads":
            global_args += words[i:i + 2]
            i += 2
        else:
            label_args.append(words[i])
            i += 1
    return global_args, label_args
