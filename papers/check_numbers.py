#!/usr/bin/env python3
"""Every number in a paper's README traceable to the committed data it cites (issue 22, item 4).

Run from the repository root: `python3 papers/check_numbers.py [README ...]` checks every
`papers/*/README.md` (or the READMEs named) and exits 1 on any mismatch, naming README, line, cell,
what the README shows and what the data gives; `--self-test` checks that the fixtures under
tests/fixtures/check_numbers/ (one deliberate mismatch, one unmarked table) are reported. Standard
library only, so CI needs nothing but python3.

Annotations are HTML comments (invisible in the rendered README):

* just above a table (blank lines between are allowed), one of
    <!-- check: tables.md -->       every line of the table must appear verbatim in that file (the
                                    output of an analysis script, made from the data)
    <!-- check: none (REASON) -->   the table holds no data-derived numbers (parameters, the runs'
                                    settings, targets); REASON is required
    <!-- check: FILE                the table's numbers recomputed from FILE (.csv; .json; .txt, a
    rows: PREDICATE                 program's output, one row: its text; a glob such as dir/*.csv
    COL: EXPR                       joins the files' rows, each with _file, its stem). PREDICATE
    ... -->                         (Python over x, a file row, and c, the README row's cells) picks
                                    the rows of a README row; each EXPR gives, in order, the numbers
                                    of cell COL (0-based index or exact header) from rows (the rows
                                    picked), r (rows[0]), c, data (the whole file), read(NAME)
                                    (another file) and the helpers in HELPERS; a string in its
                                    result must occur in the cell ("yes"). An indented line
                                    continues the one above.
  A table without an annotation is an error, so no paper can skip its tables.
* anywhere in the prose, for a headline number:
    <!-- value: FILE: EXPR = "TEXT" -->
  TEXT must occur in the paragraph around the comment, and its numbers must equal EXPR's (rows and
  data: the file); where TEXT has braces, only the numbers inside them are compared
  ("1 : {1.46} at lambda 4").

A number matches when it equals the computed value rounded to the digits the README shows (within
half a unit of its last digit); a value of None or NaN matches a cell without a number ("not run").
Paths are relative to the README's folder, or to the repository root when they start with papers/,
experiments/, tests/ or docs/.
"""

import csv
import json
import math
import re
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COMMENT = re.compile(r"<!--\s*(check|value):(.*?)-->", re.S)
# a number as a README prints it: "66 581" (space-separated thousands), "-0.011", "1.24e-5", "12"
# ("20k", "1M" and "l8" are names, not numbers; "1.5x" is a number)
NUMBER = re.compile(
    r"(?<![\w.])-?\d{1,3}(?: \d{3})+(?![\d.])|(?<![\w.])-?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![^\Wx])"
)


class Row(dict):
    """A CSV row whose fields read as attributes, numbers as numbers."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def as_value(text):
    """A CSV field as int, float or the string itself."""
    for kind in (int, float):
        try:
            return kind(text)
        except (TypeError, ValueError):
            pass
    return text


def num(text, k=0):
    """The k-th number in a README cell (for predicates: `num(c[0]) == x.theta`)."""
    found = [float(m.group().replace(" ", "")) for m in NUMBER.finditer(text.replace("\u2212", "-"))]
    return found[k] if k < len(found) else None


def where(rows, **eq):
    """The rows whose fields equal the given values."""
    return [x for x in rows if all(x.get(k) == v for k, v in eq.items())]


def one(rows, **eq):
    """The single row with the given field values (an error when there is none or several)."""
    found = where(rows, **eq)
    if len(found) != 1:
        raise LookupError(f"{len(found)} rows with {eq}")
    return found[0]


def grab_all(text, pattern):
    """Every match of a regex in a text output, each as the tuple of its groups as numbers."""
    return [tuple(float(g) for g in m.groups()) for m in re.finditer(pattern, text)]


def grab(text, pattern):
    """The groups of the first match of a regex in a text output, as numbers."""
    found = grab_all(text, pattern)
    if not found:
        raise LookupError(f"no match for {pattern!r}")
    return list(found[0])


HELPERS = {
    "Row": Row,
    "grab": grab,
    "grab_all": grab_all,
    "num": num,
    "where": where,
    "one": one,
    "min": min,
    "max": max,
    "sum": sum,
    "median": statistics.median,
    "len": len,
    "abs": abs,
    "round": round,
    "sorted": sorted,
    "any": any,
    "all": all,
    "str": str,
    "float": float,
    "int": int,
    "math": math,
}


def load(path):
    if path.suffix == ".json":  # a list of records (polydem bench) reads like CSV rows
        data = json.loads(path.read_text())
        if isinstance(data, list) and all(isinstance(x, dict) for x in data):
            return [Row(x) for x in data]
        return data
    if path.suffix == ".txt":  # a program's output: one row, the text, read with grab()
        return [path.read_text()]
    with path.open(newline="") as f:
        return [Row((k, as_value(v)) for k, v in rec.items()) for rec in csv.DictReader(f)]


def rows_of(path):
    """The rows one of several cited files adds: a `polydem bench` report's strategies (its JSON is
    an object since the repeats are kept), else load()'s rows."""
    data = load(path)
    if isinstance(data, dict) and isinstance(data.get("strategies"), list):
        return [Row(x) for x in data["strategies"]]
    return data


def flatten(value):
    """An expression's result as a flat list of numbers (None for a missing one)."""
    if isinstance(value, (list, tuple)):
        return [v for item in value for v in flatten(item)]
    if value is None or value == "":
        return [None]
    return [value if isinstance(value, str) else float(value)]


def decimals(text):
    """Half a unit of the last digit shown in a printed number."""
    mantissa, _, exp = text.replace(" ", "").lower().partition("e")
    places = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (int(exp or 0) - places)


def compare(shown, values):
    """Mismatches between a README text and computed values: a list of (found, expected) pairs."""
    words = [v for v in values if isinstance(v, str)]
    bad = [(shown, w) for w in words if w not in shown.replace("**", "")]
    values = [v for v in values if not isinstance(v, str)]
    shown = shown.replace("\u2212", "-")  # a typeset minus sign
    printed = [m.group() for m in NUMBER.finditer(shown)]
    for i, value in enumerate(values):
        missing = value is None or (isinstance(value, float) and math.isnan(value))
        if i >= len(printed):
            if not missing:
                bad.append(("(no number)", value))
            continue
        if missing:
            bad.append((printed[i], "none"))
            continue
        found = float(printed[i].replace(" ", ""))
        if abs(found - value) > decimals(printed[i]) * (1 + 1e-9) + 1e-12 * abs(value):
            bad.append((printed[i], value))
    return bad


def cells(line):
    """A table row's cells (an escaped \\| stays inside its cell)."""
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]


class Checker:
    def __init__(self):
        self.errors = []

    def fail(self, readme, line, msg):
        self.errors.append(f"{readme}:{line}: {msg}")

    def resolve(self, readme, name):
        name = name.strip()
        top = name.split("/")[0]
        base = ROOT if (ROOT / top).is_dir() and top in ("papers", "experiments", "tests", "docs") else readme.parent
        return base / name

    def check_file(self, readme):
        rel = readme.relative_to(ROOT) if ROOT in readme.parents else readme
        text = readme.read_text()
        lines = text.split("\n")
        ends = {}  # the table annotations by the line they end on
        for m in COMMENT.finditer(text):
            first = text.count("\n", 0, m.start()) + 1
            if m.group(1) == "value":
                self.check_value(rel, readme, first, m.group(2).strip(), text, m.start(), m.end())
            else:
                ends[text.count("\n", 0, m.end()) + 1] = (first, m.group(2).strip())
        i = 0
        while i < len(lines):
            if not lines[i].startswith("|"):
                i += 1
                continue
            j = i
            while j < len(lines) and lines[j].startswith("|"):
                j += 1
            table = (i + 1, lines[i:j])
            k = i  # 1-based number of the line above the table
            while k >= 1 and not lines[k - 1].strip():
                k -= 1
            if k in ends:
                self.check_table(rel, readme, *ends.pop(k), table)
            else:
                self.fail(rel, i + 1, "table without a <!-- check: ... --> annotation above it")
            i = j
        for first, _ in ends.values():
            self.fail(rel, first, "a <!-- check: ... --> annotation with no table right below it")

    def check_table(self, rel, readme, at, body, table):
        first, rows = table
        head, *spec = body.split("\n")
        head = head.strip()
        if head.startswith("none"):
            if not re.match(r"none\s*\(.+\)", head):
                self.fail(rel, at, "`check: none` needs a reason in parentheses")
            return
        if "*" in head:  # several CSVs: their rows together, each with _file, the file's stem
            paths = sorted(self.resolve(readme, head).parent.glob(Path(head).name))
            if not paths:
                self.fail(rel, at, f"cites {head}, which matches no committed file")
                return
            data = [Row(x, _file=p.stem) for p in paths for x in rows_of(p)]
            path = paths[0]
        else:
            path = self.resolve(readme, head)
            if not path.is_file():
                self.fail(rel, at, f"cites {head}, which is not committed")
                return
            data = load(path)
        if path.suffix == ".md":
            have = set(line.rstrip() for line in path.read_text().split("\n"))
            for n, line in enumerate(rows):
                if line.rstrip() not in have:
                    self.fail(rel, first + n, f"row not in {head}: {line[:100]}")
            return
        header = cells(rows[0])
        predicate = None
        columns = []
        joined = []  # an indented line continues the expression above it
        for line in spec:
            if line[:1].isspace() and joined:
                joined[-1] += " " + line.strip()
            elif line.strip():
                joined.append(line)
        for line in joined:
            key, _, expr = line.partition(":")
            key = key.strip()
            try:
                code = compile(expr.strip(), f"{rel}:{at}", "eval")
            except SyntaxError as e:
                self.fail(rel, at, f"bad expression {expr.strip()!r}: {e.msg}")
                return
            if key == "rows":
                predicate = code
            elif key.isdigit():
                columns.append((int(key), code))
            elif key in header:
                columns.append((header.index(key), code))
            else:
                self.fail(rel, at, f"no column {key!r} in the table's header")
                return
        if predicate is None or not columns:
            self.fail(rel, at, "a file check needs a `rows:` line and at least one column line")
            return
        for n, line in enumerate(rows[2:], start=2):
            c = cells(line)
            env = dict(HELPERS, c=c, data=data, read=lambda name: load(self.resolve(readme, name)))
            try:
                records = data if isinstance(data, list) else [data]
                matched = [x for x in records if eval(predicate, env, {"x": x})]
            except Exception as e:  # an annotation error is a failed check, not a crash
                self.fail(rel, first + n, f"rows: {type(e).__name__}: {e}")
                continue
            if not matched:
                self.fail(rel, first + n, f"no row of {head} matches {line[:80]}")
                continue
            env.update(rows=matched, r=matched[0])
            for col, code in columns:
                if col >= len(c):
                    self.fail(rel, first + n, f"the row has no column {col}")
                    continue
                try:
                    values = flatten(eval(code, env))
                except Exception as e:
                    self.fail(rel, first + n, f"column {header[col]!r}: {type(e).__name__}: {e}")
                    continue
                for found, expected in compare(c[col], values):
                    self.fail(
                        rel,
                        first + n,
                        f"cell {header[col]!r} ({c[0]}): found {found}, {head} gives {fmt(expected)}",
                    )

    def check_value(self, rel, readme, at, body, text, start, end):
        m = re.match(r"(.+?):\s*(.+)\s=\s\"(.+)\"\s*$", body, re.S)
        if not m:
            self.fail(rel, at, 'value annotation must read `value: FILE: EXPR = "TEXT"`')
            return
        name, expr, quoted = m.groups()
        path = self.resolve(readme, name)
        if not path.is_file():
            self.fail(rel, at, f"cites {name}, which is not committed")
            return
        # the paragraph around the comment, the comment itself left out
        lo = text.rfind("\n\n", 0, start)
        hi = text.find("\n\n", end)
        paragraph = text[lo + 1 if lo >= 0 else 0 : start] + text[end : hi if hi >= 0 else len(text)]
        # braces mark the numbers the data gives ("1 : {1.46} at lambda 4"); without braces, all of them
        plain = quoted.replace("{", "").replace("}", "")
        checked = " ; ".join(re.findall(r"\{(.*?)\}", quoted)) if "{" in quoted else quoted
        if plain not in paragraph:
            self.fail(rel, at, f'"{plain}" is not in the paragraph the annotation stands in')
            return
        data = load(path)
        try:
            env = dict(HELPERS, rows=data, data=data, read=lambda name: load(self.resolve(readme, name)))
            values = flatten(eval(expr, env))
        except Exception as e:
            self.fail(rel, at, f"{expr!r}: {type(e).__name__}: {e}")
            return
        for found, expected in compare(checked, values):
            self.fail(rel, at, f'"{plain}": found {found}, {name} gives {fmt(expected)}')


def fmt(v):
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def self_test():
    """The fixture holds one deliberate mismatch and unmarked.md a table without an annotation: both
    must be reported, and nothing else."""
    fixtures = ROOT / "tests/fixtures/check_numbers"
    checker = Checker()
    checker.check_file(fixtures / "README.md")
    checker.check_file(fixtures / "unmarked.md")
    expected = [
        "README.md:12: cell 'time (ms)' (b): found 2.50, results.csv gives 2.456",
        "unmarked.md:3: table without a <!-- check: ... --> annotation above it",
    ]
    got = [e.split("check_numbers/")[-1] for e in checker.errors]
    if got != expected:
        print("self-test FAILED: expected", expected, "got", got)
        return 1
    print("self-test passed: the fixtures' mismatch and unmarked table are reported")
    return 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    readmes = [Path(a).resolve() for a in argv[1:]] or sorted(ROOT.glob("papers/*/README.md"))
    checker = Checker()
    for readme in readmes:
        checker.check_file(readme)
    for e in checker.errors:
        print(e)
    if checker.errors:
        print(f"{len(checker.errors)} mismatch(es) in {len(readmes)} README(s)")
        return 1
    print(f"every checked number agrees with its data ({len(readmes)} READMEs)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
