"""Named pass/fail checks for the python-canopen interop scripts.

Every check a script means to make is declared up front; `finish()` fails the script if
any check failed or never ran (an exception part-way leaves the rest "NOT RUN").
"""

import sys
import traceback


def fmt(value):
    """Integers in hex as well, which is how CANopen values are read."""
    if isinstance(value, bool) or not isinstance(value, int):
        return repr(value)
    return f"{value} (0x{value & 0xFFFFFFFF:X})" if value < 0 else f"{value} (0x{value:X})"


class Checks:
    def __init__(self, title, expected):
        self.title = title
        self.expected = list(expected)
        if len(set(self.expected)) != len(self.expected):
            raise ValueError("duplicate check names")
        self.results = {}

    def check(self, name, ok, detail=""):
        """Records check `name`; a check made twice keeps its first failure."""
        if name not in self.expected:
            raise KeyError(f"check {name!r} is not declared")
        ok = bool(ok)
        if name in self.results and not self.results[name][0]:
            return False
        self.results[name] = (ok, detail)
        print(f"{self.title}: {'PASS' if ok else 'FAIL'} {name}: {detail}", flush=True)
        return ok

    def equal(self, name, got, want, what=""):
        prefix = f"{what}: " if what else ""
        return self.check(name, got == want, f"{prefix}got {fmt(got)}, expected {fmt(want)}")

    def run(self, body):
        """Runs `body(self)`; an exception is reported and leaves later checks not run."""
        try:
            body(self)
        except Exception:
            print(f"{self.title}: the script stopped on an exception:", flush=True)
            traceback.print_exc(file=sys.stdout)
        return self.finish()

    def finish(self):
        missing = [n for n in self.expected if n not in self.results]
        failed = [n for n, (ok, _) in self.results.items() if not ok]
        for name in missing:
            print(f"{self.title}: NOT RUN {name}", flush=True)
        passed = len(self.results) - len(failed)
        print(
            f"{self.title}: {passed} passed, {len(failed)} failed, {len(missing)} not run "
            f"of {len(self.expected)} checks",
            flush=True,
        )
        return 0 if not failed and not missing else 1
