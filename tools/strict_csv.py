"""The strict reader of the CSV files dustdem writes, shared by tools/figures.py and
tools/ensemble_pool.py: bad input becomes one InputError naming the file (and the line and
column where there is one), which each script's main() prints as one line before exiting 1.
Only these readers and the scripts' own checks raise it, so any other exception is a bug and
keeps its traceback."""
import os
import re
import sys


class InputError(Exception):
    """Bad input, as one line naming the file."""


def warn(message):
    print("%s: warning: %s" % (os.path.basename(sys.argv[0]), message), file=sys.stderr)


def read_text(path, hint=""):
    """The whole file as text; missing, unreadable or not UTF-8 is an InputError."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise InputError("%s: missing%s" % (path, hint)) from None
    except OSError as e:
        raise InputError("%s: cannot read (%s)" % (path, e.strerror)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError("%s: not a text file (byte %d is not UTF-8)" % (path, e.start)) from None


# A number as dustdem writes it (fmt {:.10g} or {:.17g}), NaN and inf included; stricter than
# float(), which also takes spaces and underscores.
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def read_csv(path, columns, min_rows=0, growing=False, hint=""):
    """A header line, then rows of numbers, every line ending in a newline. Returns
    {column: [values]} for every column of the header; `columns` must be among them.

    A last line without its newline is a cut file. The analysis/ files are written whole
    (atomically), so there it is an error; a file a running compression appends to
    (growing=True: kinetic_pressure.csv) may be read while its last row is being written, and
    that row alone is left out with a warning, as `dustdem analyze` does for timeseries.csv."""
    text = read_text(path, hint)
    if not text:
        raise InputError("%s: empty file%s" % (path, hint))
    lines = text.split("\n")
    if lines[-1]:
        if growing and len(lines) > 1 and lines[0]:
            warn("%s: line %d ends inside a row (a run still writing it); left out" % (path, len(lines)))
        else:
            raise InputError("%s: line %d is cut off (no newline at the end of the file)" % (path, len(lines)))
    lines.pop()
    header = lines[0].split(",")
    if len(set(header)) != len(header):
        raise InputError("%s: line 1: a column name appears twice" % path)
    for c in columns:
        if c not in header:
            raise InputError("%s: no column %r%s" % (path, c, hint))
    data = {c: [] for c in header}
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split(",")
        if len(fields) != len(header):
            raise InputError("%s: line %d has %d fields, the header has %d" % (path, number, len(fields), len(header)))
        for name, field in zip(header, fields):
            if not NUMBER.fullmatch(field):
                raise InputError("%s: line %d, column %r: %r is not a number" % (path, number, name, field[:40]))
            data[name].append(float(field))
    if len(lines) - 1 < min_rows:
        raise InputError("%s: no data rows" % path if min_rows == 1 else "%s: fewer than %d data rows" % (path, min_rows))
    return data
