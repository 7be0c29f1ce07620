#!/usr/bin/env python3
"""Chain-assembly suspension on an NX x NY grid: the placement of examples/chain_suspension.rs
(the generator of inputs/examples/chains_256.toml) in a box that need not be square.

    scripts/chain_scene.py OUT SEED COUNT NX NY [END]

Same cell size (0.8 um), particle mix, conductivities, wall clearance (10 um), gap (4 cells),
LCG and order of random draws as the Rust generator, and the same field strength (electrode
potentials +-0.5 V x width / 150 um). With `SEED COUNT NX NY` = `1 256 384 384` the text from
`[domain]` on is byte for byte inputs/examples/chains_256.toml (scripts/weak_scaling.sh checks
this before using it). The scene is not validated here: run `depsim check OUT`.
"""
import math
import sys

H = 0.8
WALL_CLEARANCE = 10.0
GAP_CELLS = 4.0
MASK = (1 << 64) - 1


class Lcg:
    def __init__(self, seed):
        self.s = seed & MASK

    def next(self):
        self.s = (self.s * 6364136223846793005 + 1442695040888963407) & MASK
        return (self.s >> 11) / float(1 << 53)


def rround(x, digits):
    """Rust's `(x * 10^d).round() / 10^d` (halves away from zero)."""
    s = 10.0 ** digits
    y = x * s
    r = math.floor(abs(y) + 0.5)
    # f64::round: exact halves go away from zero; floor(|y| + 0.5) agrees except when
    # |y| + 0.5 rounds up in floating point, impossible for the magnitudes here (< 2^52).
    return math.copysign(r, y) / s


def disp(x):
    """Rust's `{}` for f64: shortest round-trip digits, no exponent, no trailing `.0`."""
    r = repr(float(x))
    if "e" in r or "E" in r:
        r = format(x, "f").rstrip("0").rstrip(".")  # not reached for the values written here
    if r.endswith(".0"):
        r = r[:-2]
    return r


def exp_fmt(x):
    """Rust's `{:e}` for the two conductivities written (1e-5, 1e-3)."""
    m, e = ("%e" % x).split("e")
    m = m.rstrip("0").rstrip(".")
    return "%se%d" % (m, int(e))


def place(seed, count, width, height):
    rng = Lcg(seed)
    min_gap = GAP_CELLS * H
    bodies = []
    tries = 0
    while len(bodies) < count:
        tries += 1
        if tries > 200 * count + 100_000:
            sys.exit("chain_scene.py: placed only %d of %d particles in %d tries"
                     % (len(bodies), count, tries))
        pick = rng.next()
        if pick < 0.4:
            kind = ("circle", 3.0)
        elif pick < 0.8:
            kind = ("circle", 4.5)
        else:
            kind = ("ellipse", 6.0, 3.0, rround(180.0 * rng.next(), 1))
        sigma = 1e-3 if rng.next() < 0.125 else 1e-5
        r = kind[1]
        span_x = width - 2.0 * (WALL_CLEARANCE + r)
        span_y = height - 2.0 * (WALL_CLEARANCE + r)
        cx = rround(WALL_CLEARANCE + r + span_x * rng.next(), 3)
        cy = rround(WALL_CLEARANCE + r + span_y * rng.next(), 3)
        ok = True
        for b in bodies:
            d = math.hypot(cx - b[1][0], cy - b[1][1])
            br = b[0][1] if b[0][0] == "circle" else max(b[0][1], b[0][2])
            if d - r - br < min_gap:
                ok = False
                break
        if ok:
            bodies.append((kind, (cx, cy), sigma))
    return bodies


def scene_text(seed, count, nx, ny, end, bodies):
    width = rround(nx * H, 6)
    height = rround(ny * H, 6)
    v = rround(0.5 * width / 150.0, 6)
    more = sum(1 for b in bodies if b[2] > 1e-4)
    s = (
        "# A chain-assembly suspension of %d particles (%d of them 1e-3 S/m, the rest 1e-5 S/m,\n"
        "# in 1e-4 S/m fluid) on %d x %d cells of 0.8 um, written by\n"
        "# `scripts/chain_scene.py OUT %d %d %d %d %s` (the placement of\n"
        "# examples/chain_suspension.rs in a box of any aspect ratio); do not edit by hand.\n"
        % (count, more, nx, ny, seed, count, nx, ny, disp(end))
    )
    s += ("[domain]\nwidth = %s\nheight = %s\ncells = [%d, %d]\n\n"
          "[electric]\nleft_potential = -%s\nright_potential = %s\n\n"
          "[fluid]\nconductivity = 1e-4\n"
          % (disp(width), disp(height), nx, ny, disp(v), disp(v)))
    for kind, (x, y), sigma in bodies:
        if kind[0] == "circle":
            s += '\n[[particles]]\nshape = "circle"\nradius = %s\n' % disp(kind[1])
        else:
            s += ('\n[[particles]]\nshape = "ellipse"\nsemi_axes = [%s, %s]\nangle = %s\n'
                  % (disp(kind[1]), disp(kind[2]), disp(kind[3])))
        s += "center = [%.3f, %.3f]\nconductivity = %s\n" % (x, y, exp_fmt(sigma))
    s += ("\n[time]\nend = %s\nmax_step = 0.05\n\n"
          "[output]\ndirectory = \"out/chains_%d\"\nevery = 0.25\ncheckpoint_every = 0.5\n"
          % (disp(end), count))
    return s


def main():
    a = sys.argv[1:]
    if len(a) not in (5, 6):
        sys.exit("usage: scripts/chain_scene.py OUT SEED COUNT NX NY [END]")
    out, seed, count, nx, ny = a[0], int(a[1]), int(a[2]), int(a[3]), int(a[4])
    end = float(a[5]) if len(a) == 6 else 3.0
    bodies = place(seed, count, rround(nx * H, 6), rround(ny * H, 6))
    with open(out, "w") as f:
        f.write(scene_text(seed, count, nx, ny, end, bodies))


if __name__ == "__main__":
    main()
