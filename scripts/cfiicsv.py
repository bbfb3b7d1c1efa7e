"""Reading a CSV file with a header row for cfii's scripts (pure Python, no
packages needed). Whatever makes a file unusable (missing, a folder,
unreadable, not UTF-8 text, binary, a field or a line too long, a row whose
number of fields is not the header's, a value that is not a number) is a
CSVError whose text is one line, 'FILE: reason' or 'FILE:LINE: reason'; the
scripts print it after their name and exit with 2. A UTF-8 byte-order mark
is skipped; blank lines are no rows."""
import csv

MAX_LINE = 16 << 20  # bytes: a longer line (or a file without newlines) is not a CSV's


class CSVError(Exception):
    pass


def shown(text, limit=60):
    """text for a one-line message: control characters escaped, at most
    limit characters."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))
    return text if len(text) <= limit else text[:limit - 3] + "..."


class Reader:
    """The rows of path, each (line number, fields), the header first."""

    def __init__(self, path):
        self.path, self.line = path, 0
        try:
            self.f = open(path, "rb")
        except OSError as e:
            raise CSVError(f"{shown(path, 400)}: {e.strerror or e}") from None

    def error(self, why, line=None):
        return CSVError(f"{shown(self.path, 400)}:{self.line if line is None else line}: {why}")

    def _lines(self):
        while True:
            try:
                b = self.f.readline(MAX_LINE + 1)
            except OSError as e:
                raise self.error(f"cannot read: {e.strerror or e}", self.line + 1) from None
            if not b:
                return
            self.line += 1
            if b"\0" in b:
                raise self.error("a NUL byte: not a text file, not a CSV")
            if len(b) > MAX_LINE:
                raise self.error(f"a line longer than {MAX_LINE >> 20} MiB: not a CSV")
            if self.line == 1 and b.startswith(b"\xef\xbb\xbf"):
                b = b[3:]
            try:
                yield b.decode("utf-8")
            except UnicodeDecodeError as e:
                raise self.error(f"not UTF-8 text (byte 0x{b[e.start]:02x} at column "
                                 f"{e.start + 1})") from None

    def __iter__(self):
        with self.f:
            reader = csv.reader(self._lines())
            while True:
                try:
                    row = next(reader)
                except StopIteration:
                    return
                except csv.Error as e:
                    if "field larger than field limit" in str(e):
                        raise self.error(f"a field longer than {csv.field_size_limit()} "
                                         "characters: not a CSV of numbers") from None
                    raise self.error(f"not CSV ({e})") from None
                if row:
                    yield self.line, row


def header_of(path, rows):
    """The header of the rows of a Reader (the first row)."""
    for line, row in rows:
        return row
    raise CSVError(f"{shown(path, 400)}: empty, no header row")


def check_width(path, header, line, row):
    if len(row) != len(header):
        raise CSVError(f"{shown(path, 400)}:{line}: {len(row)} field{'s' if len(row) != 1 else ''}"
                       f", the header has {len(header)}")


def number(path, line, column, text):
    """A field as a float (nan and inf too)."""
    try:
        return float(text)
    except ValueError:
        raise CSVError(f"{shown(path, 400)}:{line}: {shown(column)}: '{shown(text)}' is not a "
                       "number") from None


def columns(names, limit=12):
    """The header's names for a message."""
    return ", ".join(shown(n, 30) for n in names[:limit]) + (", ..." if len(names) > limit else "")
