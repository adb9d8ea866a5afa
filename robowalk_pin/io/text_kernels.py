"""Compiled (numba) text of long numeric tables: numbers written as ``%.17g`` (exact) and read as ``float()`` does.

Python formats a float in ~0.3–0.6 µs (``repr``); a report row of a long trial holds ~120 of them, which would
cost more than the trial's dynamics. This kernel writes the same text as ``"%.17g" % x`` in tens of
nanoseconds:

* the 17 significant digits D (10¹⁶ ≤ D < 10¹⁷) and the decimal exponent E of x ≈ D · 10^(E−16) come from
  the product ``|x| · 10^(16−E)`` in double-double arithmetic (Dekker's exact product of two doubles, and
  10^k stored as the unevaluated sum of two doubles, :data:`POW10_HI` + :data:`POW10_LO`), so its error is
  ~2⁻¹⁰⁴ relative and the rounding of D to the nearest integer (ties to even) is the correct one;
  E starts at ``floor(log10|x|)`` and is moved by one when D falls outside [10¹⁶, 10¹⁷);
* the layout is ``%g``'s: fixed notation when −4 ≤ E < 17, else ``d.ddde±XX``, trailing zeros (and
  a bare decimal point) removed; ``nan``, ``inf``, ``-inf``, ``0``, ``-0``.

Seventeen significant digits identify every double, so ``float(text) == x``. The double-double power table
is exact to 2⁻¹⁰⁶ for 10^−340 … 10^340; below |x| ≈ 10⁻²⁹⁰ its low part is subnormal and the last digit
may be off by one (still within 10⁻¹⁶ relative). ``tests/test_long_trial_io.py`` compares the kernel with
Python's ``%.17g``.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit

__all__ = ["MAX_CHARS", "POW10", "POW10_HI", "POW10_LO", "format_table", "parse_table"]

#: Longest text of one number (``-1.2345678901234567e-308``).
MAX_CHARS = 24
#: Smallest and largest k of the power table (k = 16 − E, E from −324 to 308).
_KMIN, _KMAX = -300, 345
#: Beyond ±_KSHIFT the table holds 10^k · 2^∓256 and |x| is scaled by 2^±256 (exactly), so no part under- or
#: overflows.
_KSHIFT = 250


def _pow10_table() -> tuple[np.ndarray, np.ndarray]:
    """10^k · 2^−s(k) for k in [_KMIN, _KMAX] as (hi, lo): hi the nearest double, lo the nearest double to the rest."""
    hi = np.empty(_KMAX - _KMIN + 1)
    lo = np.empty_like(hi)
    for i, k in enumerate(range(_KMIN, _KMAX + 1)):
        shift = 256 if k > _KSHIFT else -256 if k < -_KSHIFT else 0
        exact = Fraction(10) ** k / Fraction(2) ** shift
        hi[i] = float(exact)
        lo[i] = float(exact - Fraction(hi[i]))
    return hi, lo


POW10_HI, POW10_LO = _pow10_table()
#: 10^E for E in [−330, 308] (the nearest doubles): the first guess of E.
POW10 = np.array([float(Fraction(10) ** e) for e in range(-330, 309)])


@njit(cache=True, inline="always")
def _split(a):
    """Dekker's split of a into hi + lo, each with 26 significant bits."""
    c = 134217729.0 * a  # 2^27 + 1
    hi = c - (c - a)
    return hi, a - hi


@njit(cache=True, inline="always")
def _scaled(ax, k, hi_table, lo_table):
    """|x| · 10^k as a double-double (h, l), |l| ≤ ulp(h)/2."""
    ph, pl = hi_table[k - _KMIN], lo_table[k - _KMIN]
    if k > _KSHIFT:
        ax = ax * 1.157920892373162e77  # 2^256, exact
    elif k < -_KSHIFT:
        ax = ax * 8.636168555094445e-78  # 2^-256, exact
    p = ax * ph
    a1, a2 = _split(ax)
    b1, b2 = _split(ph)
    err = ((a1 * b1 - p) + a1 * b2 + a2 * b1) + a2 * b2
    e = err + ax * pl
    h = p + e
    return h, e - (h - p)


@njit(cache=True, inline="always")
def _rounded(h, low):
    """The integer nearest to the double-double h + low (ties to even).

    h ≥ 2^53 is an integer, so the fraction of h + low is low's.
    """
    d = np.int64(h)
    r = np.rint(low)
    if abs(low - r) == 0.5:  # a tie: to the even one of d + floor(low), d + floor(low) + 1
        f = math.floor(low)
        d += np.int64(f)
        return d + (d & 1)
    return d + np.int64(r)


@njit(cache=True, inline="always")
def _digits(ax, hi_table, lo_table, exact10):
    """(D, E): 17 significant digits D and the decimal exponent E of ax > 0 (module docstring).

    E is exact: ``10^16 ≤ |x| · 10^(16−E) < 10^17`` is tested on the double-double product, before rounding (a
    double just under a power of ten, such as 1e-7, belongs to the decade below); D rounded up to 10^17 moves E.
    """
    e10 = int(math.floor((math.frexp(ax)[1] - 1) * 0.30102999566398120))  # log10(2): E or E − 1
    if e10 < 308 and ax >= exact10[e10 + 331]:
        e10 += 1
    h, low = _scaled(ax, 16 - e10, hi_table, lo_table)
    if h < 1e16 or (h == 1e16 and low < 0.0):
        e10 -= 1
        h, low = _scaled(ax, 16 - e10, hi_table, lo_table)
    elif h > 1e17 or (h == 1e17 and low >= 0.0):
        e10 += 1
        h, low = _scaled(ax, 16 - e10, hi_table, lo_table)
    d = _rounded(h, low)
    if d >= 100000000000000000:  # rounded up into the next decade
        return np.int64(10000000000000000), e10 + 1
    return d, e10


@njit(cache=True, inline="always")
def _write_number(x, out, pos, hi_table, lo_table, exact10, digits):
    """Write ``%.17g`` of x into out[pos:]; returns the new position."""
    if x != x:
        out[pos], out[pos + 1], out[pos + 2] = 110, 97, 110  # nan
        return pos + 3
    if x < 0.0 or (x == 0.0 and np.signbit(x)):
        out[pos] = 45  # -
        pos += 1
        x = -x
    if x == np.inf:
        out[pos], out[pos + 1], out[pos + 2] = 105, 110, 102  # inf
        return pos + 3
    if x == 0.0:
        out[pos] = 48
        return pos + 1
    d, e10 = _digits(x, hi_table, lo_table, exact10)
    if 0 <= e10 < 17:  # the common case: digits, a point after the (E + 1)-th, trailing zeros dropped
        end = pos + 18  # 17 digits and the point
        u = np.uint64(d)
        j = end - 1
        point = pos + e10 + 1
        for _ in range(17):
            if j == point:
                out[j] = 46
                j -= 1
            out[j] = 48 + u % np.uint64(10)
            u = u // np.uint64(10)
            j -= 1
        k = end - 1
        while out[k] == 48 and k > point:
            k -= 1
        if k == point:
            return point
        return k + 1
    u = np.uint64(d)
    for i in range(16, 0, -2):  # two digits per division
        r = u % np.uint64(100)
        u = u // np.uint64(100)
        digits[i] = r % np.uint64(10)
        digits[i - 1] = r // np.uint64(10)
    digits[0] = u
    last = 16
    while last > 0 and digits[last] == 0:
        last -= 1
    if -4 <= e10 < 17:
        out[pos], out[pos + 1] = 48, 46  # "0."
        pos += 2
        for _ in range(-e10 - 1):
            out[pos] = 48
            pos += 1
        for i in range(last + 1):
            out[pos] = 48 + digits[i]
            pos += 1
        return pos
    out[pos] = 48 + digits[0]
    pos += 1
    if last > 0:
        out[pos] = 46
        pos += 1
        for i in range(1, last + 1):
            out[pos] = 48 + digits[i]
            pos += 1
    out[pos] = 101  # e
    out[pos + 1] = 45 if e10 < 0 else 43
    pos += 2
    ex = -e10 if e10 < 0 else e10
    if ex >= 100:
        out[pos] = 48 + ex // 100
        pos += 1
    out[pos], out[pos + 1] = 48 + (ex // 10) % 10, 48 + ex % 10
    return pos + 2


@njit(cache=True)
def _format_table(values, sep, out, hi_table, lo_table, exact10):
    """Rows of ``values`` (N, k) as ``sep``-separated text lines into ``out``; returns the length written."""
    digits = np.empty(17, dtype=np.int64)
    pos = 0
    n, k = values.shape
    for i in range(n):
        for j in range(k):
            pos = _write_number(values[i, j], out, pos, hi_table, lo_table, exact10, digits)
            out[pos] = sep if j < k - 1 else 10
            pos += 1
    return pos


def format_table(values: np.ndarray, sep: str) -> bytes:
    """The rows of ``values`` (N, k) as ASCII text, each number ``%.17g``, ``sep`` between, a newline after each."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    if values.ndim != 2 or values.shape[1] == 0:
        return b""
    out = np.empty(values.shape[0] * values.shape[1] * (MAX_CHARS + 1), dtype=np.uint8)
    n = _format_table(values, np.uint8(ord(sep)), out, POW10_HI, POW10_LO, POW10)
    return out[:n].tobytes()


# ----------------------------------------------------------------------------- reading

_BAD = -2  # a line the kernel does not take: the caller parses the piece line by line
_HARD_CAP = 4096


@njit(cache=True, inline="always")
def _is_space(c):
    return c == 32 or c == 9 or c == 13 or c == 11 or c == 12


@njit(cache=True, inline="always")
def _lower(c):
    return c + 32 if 65 <= c <= 90 else c


@njit(cache=True)
def _word(buf, i, end, word):
    """Whether buf[i:i + len(word)] spells ``word`` (ASCII, any case) and ends the token."""
    n = len(word)
    if i + n > end:
        return False
    for j in range(n):
        if _lower(buf[i + j]) != word[j]:
            return False
    return i + n == end


@njit(cache=True)
def _value(m, e10, neg, hi_table, lo_table):
    """M · 10^e10 (0 < m < 10^18) correctly rounded, or NaN when the kernel cannot be sure (the caller uses float())."""
    if m <= 9007199254740992 and -22 <= e10 <= 22:  # Clinger: both operands exact, one rounding
        v = float(m) * hi_table[e10 - _KMIN] if e10 >= 0 else float(m) / hi_table[-e10 - _KMIN]
        return -v if neg else v
    k = e10
    if k < _KMIN or k > _KMAX:
        return np.nan
    mh = float(m)
    ml = float(m - np.int64(mh))
    ph, pl = hi_table[k - _KMIN], lo_table[k - _KMIN]
    p = mh * ph
    a1, a2 = _split(mh)
    b1, b2 = _split(ph)
    err = ((a1 * b1 - p) + a1 * b2 + a2 * b1) + a2 * b2
    e = err + (mh * pl + ml * ph)
    h = p + e
    low = e - (h - p)
    half = 0.5 * (np.nextafter(h, np.inf) - h)
    if abs(abs(low) - half) <= 1e-30 * h:  # too near a tie between two doubles
        return np.nan
    if k > _KSHIFT:  # the table held 10^k · 2^−256
        h *= 1.157920892373162e77  # exact unless it overflows
    elif k < -_KSHIFT:  # the table held 10^k · 2^256
        h *= 8.636168555094445e-78  # exact unless subnormal
    if not (2.2250738585072014e-308 <= h <= 1.7976931348623157e308):
        return np.nan
    return -h if neg else h


@njit(cache=True)
def _token(buf, i, end, hi_table, lo_table):
    """(value, ok, hard) of the number buf[i:end]: ok False if it is not one, hard if float() must decide."""
    neg = False
    if buf[i] == 45 or buf[i] == 43:
        neg = buf[i] == 45
        i += 1
    if i >= end:
        return 0.0, False, False
    c = _lower(buf[i])
    if c == 110:  # nan
        return np.nan, _word(buf, i, end, np.array([110, 97, 110], dtype=np.uint8)), False
    if c == 105:  # inf, infinity
        ok = _word(buf, i, end, np.array([105, 110, 102], dtype=np.uint8)) or _word(
            buf, i, end, np.array([105, 110, 102, 105, 110, 105, 116, 121], dtype=np.uint8))
        return (-np.inf if neg else np.inf), ok, False
    m = np.int64(0)
    digits = 0  # significant digits kept in m
    e10 = 0
    sticky = False
    seen = False
    while i < end and 48 <= buf[i] <= 57:
        seen = True
        d = buf[i] - 48
        if digits < 18:
            if m > 0 or d > 0:
                m = m * 10 + d
                digits += 1
        else:
            e10 += 1
            sticky |= d != 0
        i += 1
    if i < end and buf[i] == 46:
        i += 1
        while i < end and 48 <= buf[i] <= 57:
            seen = True
            d = buf[i] - 48
            if digits < 18:
                if m > 0 or d > 0:
                    m = m * 10 + d
                    digits += 1
                e10 -= 1
            else:
                sticky |= d != 0
            i += 1
    if not seen:
        return 0.0, False, False
    if i < end and (buf[i] == 101 or buf[i] == 69):
        i += 1
        eneg = False
        if i < end and (buf[i] == 45 or buf[i] == 43):
            eneg = buf[i] == 45
            i += 1
        if i >= end:
            return 0.0, False, False
        ex = 0
        while i < end and 48 <= buf[i] <= 57:
            if ex < 100000:
                ex = ex * 10 + (buf[i] - 48)
            i += 1
        e10 += -ex if eneg else ex
    if i != end:
        return 0.0, False, False
    if m == 0:
        return (-0.0 if neg else 0.0), True, False
    v = _value(m, e10, neg, hi_table, lo_table)
    if sticky and v == v:  # digits past the 18th: the value lies in (m, m + 1) · 10^e10
        if _value(m + 1, e10, neg, hi_table, lo_table) != v:
            v = np.nan
    return v, True, v != v


@njit(cache=True)
def _parse_table(buf, comma, k, out, hard, hi_table, lo_table):
    """Parse the lines of ``buf`` (k values each) into ``out``; returns (rows, status, hard tokens).

    status −1: every line parsed (blank lines skipped); ≥ 0: the index (0-based) of the first line it does not
    take. ``hard`` (H, 4) receives (row, column, start, end) of the tokens only ``float()`` can round.
    """
    n = buf.size
    i = 0
    row = 0
    line = 0
    nh = 0
    while i < n:
        j = i
        while j < n and buf[j] != 10:
            j += 1
        # the line is buf[i:j]
        a = i
        while a < j and _is_space(buf[a]):
            a += 1
        if a < j:
            col = 0
            pos = a
            while True:
                while pos < j and _is_space(buf[pos]):
                    pos += 1
                start = pos
                if comma:
                    while pos < j and buf[pos] != 44:
                        pos += 1
                    stop = pos
                    while stop > start and _is_space(buf[stop - 1]):
                        stop -= 1
                else:
                    while pos < j and not _is_space(buf[pos]):
                        pos += 1
                    stop = pos
                if stop == start or col >= k:
                    return row, line, nh
                v, ok, difficult = _token(buf, start, stop, hi_table, lo_table)
                if not ok:
                    return row, line, nh
                if difficult:
                    if nh >= hard.shape[0]:
                        return row, line, nh
                    hard[nh, 0], hard[nh, 1], hard[nh, 2], hard[nh, 3] = row, col, start, stop
                    nh += 1
                out[row, col] = v
                col += 1
                if comma:
                    if pos >= j:
                        break
                    pos += 1  # the comma
                else:
                    while pos < j and _is_space(buf[pos]):
                        pos += 1
                    if pos >= j:
                        break
            if col != k:
                return row, line, nh
            row += 1
        line += 1
        i = j + 1
    return row, -1, nh


def parse_table(raw: bytes, k: int, comma: bool) -> tuple[np.ndarray, int]:
    """The lines of ``raw`` as (rows, k) floats, each value as Python's ``float()`` reads it.

    Returns:
        ``(values, status)``: status −1 when every non-blank line held k numbers; else the 0-based index of the
        first line the kernel does not take (a wrong count, a word, a comment), and the values of the lines
        before it.
    """
    buf = np.frombuffer(raw, dtype=np.uint8)
    lines = int(np.count_nonzero(buf == 10)) + 1
    out = np.empty((lines, k))
    hard = np.empty((_HARD_CAP, 4), dtype=np.int64)
    rows, status, nh = _parse_table(buf, comma, k, out, hard, POW10_HI, POW10_LO)
    for r, c, a, b in hard[:nh]:
        out[r, c] = float(raw[a:b])
    return out[:rows], int(status)
