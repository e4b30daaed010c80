"""Comparisons of a `reproduce.sh --quick` run with the committed numbers (imported by papers/*/quick_check.py).

Each check prints one line; `Checks.finish()` exits 1 naming every number that disagreed, so a quick run fails
loudly. Standard library only.
"""
import csv
import json
import sys


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def read_json(path):
    with open(path) as f:
        return json.load(f)


class Checks:
    def __init__(self, paper):
        self.paper, self.failed, self.count = paper, [], 0

    def _report(self, ok, text):
        self.count += 1
        print(f"{'ok  ' if ok else 'FAIL'} {text}")
        if not ok:
            self.failed.append(text)

    def equal(self, name, got, want):
        """Bitwise: a deterministic run (state hashes, counts, printed figures)."""
        self._report(got == want, f'{name}: {got} (committed {want})')

    def close(self, name, got, want, rel):
        """A physics or derived number within the stated relative tolerance."""
        err = abs(got - want) / max(abs(want), 1e-300)
        self._report(err <= rel, f'{name}: {got:.6g} (committed {want:.6g}, {err:.2%} off, tolerance {rel:.2%})')

    def band(self, name, got, want, rel, load=None):
        """A timing (or a ratio of timings) within a drift band of the committed one, e.g. 0.3 for the VMs' ±30%."""
        note = f', load {load}' if load else ''
        ratio = got / want
        self._report(abs(ratio - 1) <= rel, f'{name}: {got:.4g} (committed {want:.4g}, x{ratio:.3f}, band '
                                            f'±{rel:.0%}{note})')

    def info(self, text):
        """A number shown beside the checks but not compared, with the reason in `text`."""
        print(f'info {text}')

    def finish(self):
        if self.failed:
            print(f'{self.paper} --quick: {len(self.failed)} of {self.count} checks disagree with the committed data:',
                  file=sys.stderr)
            for f in self.failed:
                print(f'  {f}', file=sys.stderr)
            sys.exit(1)
        print(f'{self.paper} --quick: all {self.count} checks agree with the committed data')


def load():
    with open('/proc/loadavg') as f:
        return ' '.join(f.read().split()[:3])
