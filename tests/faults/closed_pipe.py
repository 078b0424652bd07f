#!/usr/bin/env python3
"""Runs a command with stdout on a pipe whose read end is already closed (so the first write fails
for sure, whatever the output's size) and SIGPIPE at its default action. Prints the shell form of
the status (128 + signal when killed) and passes the command's stderr through."""
import os
import signal
import subprocess
import sys

r, w = os.pipe()
os.close(r)
ignore = sys.argv[1] == "--ignore-sigpipe"
argv = sys.argv[2:] if ignore else sys.argv[1:]


def child():
    signal.signal(signal.SIGPIPE, signal.SIG_IGN if ignore else signal.SIG_DFL)


p = subprocess.run(argv, stdout=w, stdin=subprocess.DEVNULL, preexec_fn=child, restore_signals=False)
os.close(w)
print(128 - p.returncode if p.returncode < 0 else p.returncode)
