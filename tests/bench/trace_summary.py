#!/usr/bin/env python3
"""Time per operator in a libtorch profiler trace (train_bench's VOICEFACE_TRAIN_TRACE).

Operators nest (aten::linear calls aten::addmm, an autograd node calls its operators), so
each operator's *self* time is its span minus the spans of the operators it called: the
self times add up to the traced time, and the table says where it went.

    python3 tests/bench/trace_summary.py /tmp/trace/cnn-lstm-1040.trace.json [--top 25]
"""
import argparse
import collections
import json
import sys


def self_times(events):
    """Self time and call count per operator name, from complete ("X") events per thread."""
    totals = collections.defaultdict(float)
    calls = collections.Counter()
    by_thread = collections.defaultdict(list)
    for e in events:
        if e.get("ph") == "X":
            by_thread[e.get("tid")].append((float(e["ts"]), float(e["dur"]), e["name"]))
    traced = 0.0
    for spans in by_thread.values():
        # Outer spans first: by start, and the longer of two that start together.
        spans.sort(key=lambda s: (s[0], -s[1]))
        stack = []  # [end, name, child time]
        for start, dur, name in spans:
            while stack and stack[-1][0] <= start:
                end, outer, child = stack.pop()
                totals[outer] -= child
            if stack:
                stack[-1][2] += dur
            else:
                traced += dur
            totals[name] += dur
            calls[name] += 1
            stack.append([start + dur, name, 0.0])
        while stack:
            end, outer, child = stack.pop()
            totals[outer] -= child
    return totals, calls, traced


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trace")
    parser.add_argument("--top", type=int, default=25)
    args = parser.parse_args()
    try:
        with open(args.trace) as f:
            events = json.load(f)
    except (OSError, json.JSONDecodeError) as error:
        sys.exit(f"trace_summary: cannot read {args.trace}: {error}")
    totals, calls, traced = self_times(events)
    if traced <= 0:
        sys.exit(f"trace_summary: {args.trace} holds no operator spans")
    print(f"{'operator':<44} {'calls':>8} {'self ms':>10} {'share':>7}")
    for name, us in sorted(totals.items(), key=lambda kv: -kv[1])[: args.top]:
        print(f"{name[:44]:<44} {calls[name]:>8} {us / 1000:>10.1f} {100 * us / traced:>6.1f}%")
    print(f"{'traced (outermost spans)':<44} {'':>8} {traced / 1000:>10.1f}")


if __name__ == "__main__":
    main()
