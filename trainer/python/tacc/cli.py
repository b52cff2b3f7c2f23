"""Command-line helpers for scripts built on the package (trainer/python/examples)."""

import argparse


def seed_range(text):
    """'A-B' with 0 <= A <= B as range(A, B + 1), the tools' --seeds; an argparse type, so a bad
    value is refused with the flag's name and the value."""
    try:
        first, last = (int(x) for x in text.split("-"))
        if first < 0 or last < first:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be A-B with 0 <= A <= B, got '{text}'") from None
    return range(first, last + 1)
