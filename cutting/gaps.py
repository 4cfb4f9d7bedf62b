"""No silent gaps: every null of a run's ``summary.json`` says why it is null.

**Convention.** A value that is null — ``None``, or a float that is not finite (JSON holds no
NaN or inf: :func:`cutting.results.write_json_atomic` writes them as ``null``) — at the key
``name`` of an object of the summary has, in the same object, the key ``name_reason``: one
sentence saying why there is no value (``steady`` / ``steady_reason`` at the top level,
``Fc_se`` / ``Fc_se_reason`` inside ``steady``). A null element of a list is explained by the
list's own ``<list>_reason``.

The engines and :mod:`cutting.chip` / :mod:`cutting.steady` give the reasons where the nulls
arise. The run driver then calls :func:`explain`, which (1) turns each non-finite float into
``None`` with the reason that it was not finite (unless one was given), and (2) gives any null
still without a reason :data:`NO_REASON`, so that no null is ever silent; a test runs real
short runs of both engines and asserts that :func:`unexplained` is empty and :data:`NO_REASON`
appears nowhere (``tests/invariants/test_no_silent_gaps.py``).
"""

from __future__ import annotations

import math

SUFFIX = "_reason"
#: the reason of a null whose code gave none (a bug: the test of this module forbids it)
NO_REASON = "no value, and the code that should give it recorded no reason (please report)"


def _null(v) -> bool:
    return v is None or (isinstance(v, float) and not math.isfinite(v))


def unexplained(summary: dict, prefix: str = "") -> list[str]:
    """Dotted paths of the nulls of ``summary`` without a ``<name>_reason`` (module doc)."""
    out = []
    for k, v in summary.items():
        path = f"{prefix}{k}"
        if _null(v) and not summary.get(f"{k}{SUFFIX}"):
            out.append(path)
        elif isinstance(v, dict):
            out += unexplained(v, f"{path}.")
        elif isinstance(v, list):
            for i, x in enumerate(v):
                if _null(x) and not summary.get(f"{k}{SUFFIX}"):
                    out.append(f"{path}[{i}]")
                elif isinstance(x, dict):
                    out += unexplained(x, f"{path}[{i}].")
    return out


def explain(summary: dict) -> dict:
    """``summary`` in place: non-finite floats made ``None`` with the reason that they were not
    finite, then :data:`NO_REASON` for any null still unexplained (module doc). Returns it."""
    for k in list(summary):
        v = summary[k]
        if isinstance(v, float) and not math.isfinite(v):
            summary[k] = None
            summary.setdefault(f"{k}{SUFFIX}", f"not finite ({v}) when the run ended")
        elif isinstance(v, dict):
            explain(v)
        elif isinstance(v, list):
            bad = [i for i, x in enumerate(v) if isinstance(x, float) and not math.isfinite(x)]
            for i in bad:
                v[i] = None
            if bad:
                summary.setdefault(f"{k}{SUFFIX}", f"elements {bad} not finite when the run "
                                                   "ended")
            for x in v:
                if isinstance(x, dict):
                    explain(x)
        if summary[k] is None or (isinstance(summary[k], list) and None in summary[k]):
            summary.setdefault(f"{k}{SUFFIX}", NO_REASON)
    return summary
