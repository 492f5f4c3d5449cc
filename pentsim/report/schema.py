"""The JSON report, schema `pentsim.report/1`, and a checker for it.

The schema is documented in README.md ("Cycle report JSON"); `validate()` checks a document
against it without any third-party library, so the test and any user script can use it.
"""

from __future__ import annotations

from pentsim.report.data import Summary, summaries
from pentsim.timing.timeline import Timeline

SCHEMA = "pentsim.report/1"

REGION_FIELDS = {"name": str, "executions": int, "instructions": int, "clocks": int,
                 "paired": int, "pairing_pct": float, "cpi": float, "stalls": dict, "rows": list}
ROW_FIELDS = {"addr": int, "line": int, "text": str, "executions": int, "u": int, "v": int,
              "paired": int, "stall_clocks": int, "reasons": dict, "pipe": str, "issue": int,
              "partner": (int, type(None))}


def region_json(s: Summary) -> dict:
    return {
        "name": s.name, "executions": s.executions, "instructions": s.instructions,
        "clocks": s.clocks, "paired": s.paired, "pairing_pct": round(s.pairing_pct, 3),
        "cpi": round(s.cpi, 4), "stalls": dict(s.stalls.most_common()),
        "rows": [{
            "addr": r.instr.address, "line": r.instr.loc.line, "text": r.instr.text,
            "executions": r.executions, "u": r.u, "v": r.v, "paired": r.paired,
            "stall_clocks": r.stall_clocks, "reasons": dict(r.reasons.most_common()),
            "pipe": r.last.pipe, "issue": r.last.clock, "partner": r.partner_line,
        } for r in s.rows],
    }


def report_json(timeline: Timeline, warm: bool) -> dict:
    return {"schema": SCHEMA, "cpu": timeline.cpu, "model": timeline.model, "warm": warm,
            "regions": [region_json(s) for s in summaries(timeline)]}


def validate(doc: dict) -> list[str]:
    """Every way `doc` departs from pentsim.report/1 ([] when it conforms)."""
    expect = {"schema": str, "cpu": str, "model": str, "warm": bool, "regions": list}
    problems = _fields(doc, expect, "report")
    if not isinstance(doc, dict):
        return problems
    if doc.get("schema") != SCHEMA:
        problems.append(f"schema is {doc.get('schema')!r}, not {SCHEMA!r}")
    regions = doc.get("regions")
    for n, region in enumerate(regions if isinstance(regions, list) else []):
        problems += _fields(region, REGION_FIELDS, f"regions[{n}]")
        rows = region.get("rows") if isinstance(region, dict) else None
        for m, row in enumerate(rows if isinstance(rows, list) else []):
            problems += _fields(row, ROW_FIELDS, f"regions[{n}].rows[{m}]")
            if isinstance(row, dict) and row.get("pipe") not in ("U", "V"):
                problems.append(f"regions[{n}].rows[{m}].pipe must be 'U' or 'V'")
    return problems


def _fields(obj: dict, expect: dict, where: str) -> list[str]:
    if not isinstance(obj, dict):
        return [f"{where} is not an object"]
    out = []
    for key, kind in expect.items():
        if key not in obj:
            out.append(f"{where}.{key} is missing")
        elif kind is float and isinstance(obj[key], int | float) and \
                not isinstance(obj[key], bool):
            continue
        elif not isinstance(obj[key], kind) or (kind is int and isinstance(obj[key], bool)):
            out.append(f"{where}.{key} has the wrong type")
    extra = set(obj) - set(expect)
    if extra:
        out.append(f"{where} has unknown fields {sorted(extra)}")
    return out
