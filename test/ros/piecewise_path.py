"""Shared by the slide rostest and the node bench: a device path as timed segments
((duration [s], name, f(s) -> (x, y, z) for s in [0, 1]) after t0), and the press
secant stiffness their force-step bound uses.

Not a test itself (not executable); imported from this directory.
"""


class Path:
    def __init__(self, segments, t0):
        self.segments, self.t0 = segments, t0
        self.duration = sum(s[0] for s in segments)

    def phase_at(self, t):
        u = t - self.t0
        for dur, name, f in self.segments:
            if u < dur:
                return name, f(max(u, 0.0) / dur)
            u -= dur
        return self.segments[-1][1], self.segments[-1][2](1.0)

    def __call__(self, t):
        return self.phase_at(t)[1]


def press_secant(press, step=1e-4):
    """Largest |dfz| / |dz| over every `step` [m] of a slow press, from (z, fz) pairs in
    order (quasi-static there)."""
    k = 0.0
    last = press[0] if press else None
    for z, fz in press[1:]:
        if abs(z - last[0]) >= step:
            k = max(k, abs(fz - last[1]) / abs(z - last[0]))
            last = (z, fz)
    return k
