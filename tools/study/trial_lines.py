"""The complete trial lines of a study run folder (its trials.jsonl), for the study scripts."""
import json
import os
import sys


def trial_lines(folder):
    """(path, line number, trial) for each complete line; exits naming a folder without
    trials.jsonl or a line that is not JSON. A last line without its newline is one being
    written and is skipped."""
    path = os.path.join(folder, "trials.jsonl")
    try:
        handle = open(path)
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    with handle:
        for number, line in enumerate(handle, 1):
            if not line.endswith("\n"):
                continue
            try:
                yield path, number, json.loads(line)
            except ValueError as e:
                sys.exit(f"{path}:{number}: not a trial line ({e})")
