"""The numbers the paper states for its cases (SPEC.md, "The validation experiment").

TARGETS maps (blocks, H_do [m]) to a list of targets, each
(observable, experiment range (lo, hi) or None, model value or None, the time the model reaches
it [s] or None, the time of the experiment's range [s] or None for the end of the 1.5 s window).
"""
import re

TARGETS = {
    (4, 0.0): [("max_dx_B1", (0.18, 0.18), 0.30, 1.5, 1.5), ("front_at_wall_s", None, 0.41, None, None)],
    (4, 0.010): [("max_dx_B1", (0.20, 0.26), 0.28, 1.1, None)],
    (4, 0.025): [("max_dx_B1", (0.18, 0.26), 0.23, 1.1, None)],
    (4, 0.050): [("max_dx_B1", (0.08, 0.11), 0.12, 0.8, None)],
    (9, 0.0): [("max_dx_C1", (0.08, 0.22), None, None, 1.2), ("max_dx_C2", (0.33, 0.43), None, None, 1.2)],
}
DEPTHS = [0.0, 0.010, 0.025, 0.050]


def case_of(scene):
    """((blocks, H_do), case number, dimension) of a scene named paper_case<N>_<d>d, else None."""
    m = re.match(r"paper_case(\d)_(\d)d", scene or "")
    if not m:
        return None
    case = int(m.group(1))
    return (4 if case <= 4 else 9, DEPTHS[(case - 1) % 4]), case, int(m.group(2))


def targets_of(scene):
    known = case_of(scene)
    return TARGETS.get(known[0], []) if known else []
