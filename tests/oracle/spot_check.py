#!/usr/bin/env python3
"""Spot oracle for tests/spot_diff.rs: reads one JSON array of jobs on stdin, answers
with one JSON array (same order) on stdout, so a whole batch costs one Python start.

Jobs:
  {"kind": "nba", "formula": F, "hoa": H}
      H is our Büchi automaton for F (F is ¬φ, in Spot syntax). Answer:
      {"parsed": bool, "equivalent": bool, "error": str|null}
  {"kind": "det", "phi": P, "hoa": H, "hoa_next": H2}
      H is det(B,K) and H2 is det(B,K+1) for φ = P. Answer:
      {"parsed": bool, "deterministic": bool, "in_phi": bool, "in_next": bool,
       "error": str|null}
"""
import json
import sys

import spot


def nba_job(job):
    out = {"parsed": False, "equivalent": False, "error": None}
    aut = spot.automaton(job["hoa"])
    out["parsed"] = True
    ref = spot.translate(spot.formula(job["formula"]))
    out["equivalent"] = bool(spot.are_equivalent(aut, ref))
    return out


def det_job(job):
    out = {"parsed": False, "deterministic": False, "in_phi": False,
           "in_next": False, "error": None}
    det = spot.automaton(job["hoa"])
    nxt = spot.automaton(job["hoa_next"])
    out["parsed"] = True
    out["deterministic"] = bool(spot.is_deterministic(det))
    neg = spot.translate(spot.formula.Not(spot.formula(job["phi"])))
    # L(det) ⊆ L(φ)  iff  det ∩ ¬φ = ∅
    out["in_phi"] = not det.intersects(neg)
    # L(det_K) ⊆ L(det_K+1)  iff  det_K ∩ complement(det_K+1) = ∅
    out["in_next"] = not det.intersects(spot.complement(nxt))
    return out


def main():
    jobs = json.load(sys.stdin)
    answers = []
    for job in jobs:
        try:
            if job["kind"] == "nba":
                answers.append(nba_job(job))
            else:
                answers.append(det_job(job))
        except Exception as e:  # report, do not abort the batch
            answers.append({"parsed": False, "error": f"{type(e).__name__}: {e}"})
    json.dump(answers, sys.stdout)


if __name__ == "__main__":
    main()
