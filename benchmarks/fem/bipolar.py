"""Exact series for two circular cylinders of any conductivities in a uniform field, unbounded.

    python3 bipolar.py            # self-check: interface conditions, lone-cylinder limit

Problem: div(sigma grad phi) = 0 in the plane, sigma = sigma_f in the fluid and sigma_k in
cylinder k (radius a_k), phi continuous and sigma d phi/dn continuous across each circle,
grad phi -> -E at infinity.

Bipolar coordinates (pair frame: origin O midway between the foci +-c, x' along the line of
centres from cylinder 0 to cylinder 1):
    w = xi + i eta = log((z + c) / (z - c)),   z = x' + i y' = c coth(w / 2),
cylinder 1 is xi = xi_1 = asinh(c / a_1) (centre at c coth xi_1), cylinder 0 is
xi = -xi_0, the fluid -xi_0 < xi < xi_1, infinity at w = 0.  Laplace's equation is
conformally invariant, so in each region phi = Re Phi(w) with Phi analytic:
    fluid:       Phi = -conj(E) z + sum_n (alpha_n e^{n w} + beta_n e^{-n w}),
    cylinder 1:  Phi = sum_n gamma_n e^{-n w} + const,
    cylinder 0:  Phi = sum_n lambda_n e^{n w} + const,
E = E_x' + i E_y'.  The uniform part has the expansions z = c (1 + 2 sum e^{-n w}) for
xi > 0 and z = -c (1 + 2 sum e^{n w}) for xi < 0.  Matching phi and sigma d phi/d xi at
xi = xi_1 and xi = -xi_0 mode by mode (coefficient of e^{i n eta}; the conformal factor is
the same on both sides of an interface) decouples the modes:
    a_n = -p_1 (b_n + b^u),  b_n = -p_0 (a_n + a^u),
    p_k = K_k e^{-2 n xi_k},  K_k = (sigma_k - sigma_f) / (sigma_k + sigma_f),
    a^u = 2 c conj(E),  b^u = -2 c E,  alpha_n = a_n,  beta_n = conj(b_n),
so a_n = (p_1 p_0 a^u - p_1 b^u) / (1 - p_1 p_0).  The modes decay like e^{-n xi_k} on the
interfaces; N = 45 / min(xi) + 40 terms reach round-off.

Force and torque: the fluid-side Maxwell stress T = eps_f (E E - |E|^2 I / 2) integrated on
each circle by the trapezoidal rule in eta (the integrand is analytic and periodic in eta;
the nearest singularity, infinity at w = 0, lies xi_k away: the error falls like
e^{-M xi_k}; M = 80 / min(xi) + 4000 points).  Bipolar coordinates stretch the gap, so
small gaps need no more points there.

Exterior data for the FEM: the disturbance sum_n (...) is analytic outside a disc holding
both cylinders; its Laurent coefficients about O (FFT on a circle of 1.3 times that disc)
give the exact potential on the box boundary as a short series (exterior_cf).

Units: lengths in µm, potentials in V, E in V/µm; forces N/m, torques N m/m.
"""

import math

import numpy as np

EPS0 = 8.8541878128e-12


class CylinderPair:
    def __init__(self, c0, a0, s0, c1, a1, s1, sigma_f, E, eps_r=80.0):
        c0, c1 = np.asarray(c0, float), np.asarray(c1, float)
        self.c0, self.c1, self.a0, self.a1 = c0, c1, float(a0), float(a1)
        self.eps = eps_r * EPS0
        dvec = c1 - c0
        d = float(np.hypot(*dvec))
        if d <= a0 + a1:
            raise ValueError("bipolar: the cylinders overlap or touch")
        e = dvec / d
        self.theta = math.atan2(e[1], e[0])
        c = math.sqrt((d * d - (a0 + a1) ** 2) * (d * d - (a0 - a1) ** 2)) / (2 * d)
        x1 = math.sqrt(a1 * a1 + c * c)
        self.O = c1 - x1 * e
        self.c = c
        self.xi1, self.xi0 = math.asinh(c / a1), math.asinh(c / a0)
        rot = np.exp(-1j * self.theta)
        Ep = complex(E[0], E[1]) * rot  # E_x' + i E_y'
        self.Ebar = Ep.conjugate()
        K1 = (s1 - sigma_f) / (s1 + sigma_f)
        K0 = (s0 - sigma_f) / (s0 + sigma_f)
        N = int(45 / min(self.xi0, self.xi1)) + 40
        n = np.arange(1, N + 1)
        p1 = K1 * np.exp(-2 * n * self.xi1)
        p0 = K0 * np.exp(-2 * n * self.xi0)
        au = 2 * c * Ep.conjugate()
        bu = -2 * c * Ep
        a = (p1 * p0 * au - p1 * bu) / (1 - p1 * p0)
        b = -p0 * (a + au)
        self.n = n
        self.alpha = a
        self.beta = np.conj(b)
        # interiors (for the self-check): g = conj(gamma), l = lambda
        self.gamma = np.conj(a * np.exp(2 * n * self.xi1) + b + bu)
        self.lam = a + au + b * np.exp(2 * n * self.xi0)
        self.K = (K0, K1)
        self.sigma = (s0, s1, sigma_f)

    def to_pair(self, x, y):
        return ((x - self.O[0]) + 1j * (y - self.O[1])) * np.exp(-1j * self.theta)

    def w_of(self, z):
        return np.log((z + self.c) / (z - self.c))

    def disturbance(self, w):
        """S(w) = sum alpha_n e^{nw} + beta_n e^{-nw} (fluid), and dS/dw."""
        w = np.asarray(w)[..., None]
        ep, em = np.exp(self.n * w), np.exp(-self.n * w)
        S = (self.alpha * ep + self.beta * em).sum(-1)
        dS = (self.n * (self.alpha * ep - self.beta * em)).sum(-1)
        return S, dS

    def fluid_field_pair(self, w):
        """Complex potential Phi and E_x' + i E_y' at fluid points given by w."""
        z = self.c / np.tanh(w / 2)
        S, dS = self.disturbance(w)
        dwdz = -2 * self.c / (z * z - self.c * self.c)
        dPhi = -self.Ebar + dS * dwdz
        return -self.Ebar * z + S, np.conj(-dPhi)

    def force_torque(self, k, M=None):
        """(F_x, F_y, tau) on cylinder k in the lab frame: N/m, N m/m."""
        xi = self.xi1 if k == 1 else -self.xi0
        if M is None:
            M = int(80 / min(self.xi0, self.xi1)) + 4000
        eta = 2 * np.pi * np.arange(M) / M
        w = xi + 1j * eta
        z = self.c / np.tanh(w / 2)
        dzdw = -self.c / (2 * np.sinh(w / 2) ** 2)
        ds = np.abs(dzdw) * (2 * np.pi / M)
        nrm = (-1 if k == 1 else 1) * dzdw / np.abs(dzdw)  # outward normal of cylinder k
        _, E = self.fluid_field_pair(w)
        rot = np.exp(1j * self.theta)
        E, nrm, z = E * rot, nrm * rot, z * rot + complex(*self.O)
        En = (E.real * nrm.real + E.imag * nrm.imag)
        E2 = np.abs(E) ** 2
        Tn = self.eps * (E * En - 0.5 * E2 * nrm)
        F = (Tn * ds).sum()
        ck = self.c1 if k == 1 else self.c0
        r = z - complex(*ck)
        tau = ((r.real * Tn.imag - r.imag * Tn.real) * ds).sum()
        return np.array([F.real * 1e6, F.imag * 1e6, tau])

    def laurent(self, m_max=40):
        """Coefficients mu_m (m = 0..m_max) of S = sum mu_m z'^{-m} about O (pair frame)."""
        R = 1.3 * max(abs(self.c / math.tanh(self.xi1 / 2)) + self.a1, abs(self.c / math.tanh(self.xi0 / 2)) + self.a0)
        L = 512
        th = 2 * np.pi * np.arange(L) / L
        z = R * np.exp(1j * th)
        S, _ = self.disturbance(self.w_of(z))
        c = np.fft.fft(S) / L  # S = sum_m mu_m R^{-m} e^{-i m th}: coefficient of e^{-i m th} is index L - m
        mu = np.array([c[0]] + [c[L - m] * R**m for m in range(1, m_max + 1)])
        return mu, R

    def potential_lab(self, x, y, E):
        """phi at fluid points (lab coordinates), up to the constant, from the Laurent series
        (far points) -- the same function exterior_cf gives NGSolve."""
        mu, _ = self.laurent()
        zp = self.to_pair(np.asarray(x, float), np.asarray(y, float))
        S = sum(mu[m] * zp ** (-m) for m in range(1, len(mu)))
        return -(E[0] * (x - self.O[0]) + E[1] * (y - self.O[1])) + S.real

    def exterior_cf(self, E, m_max=40):
        """NGSolve coefficient function of the exact potential (V, µm) for the box boundary."""
        from ngsolve import atan2, cos, sin, sqrt
        from ngsolve import x as X_
        from ngsolve import y as Y_

        mu, R = self.laurent(m_max)
        ct, st = math.cos(self.theta), math.sin(self.theta)
        Xr, Yr = X_ - self.O[0], Y_ - self.O[1]
        u = ct * Xr + st * Yr
        v = -st * Xr + ct * Yr
        r = sqrt(u * u + v * v)
        th = atan2(v, u)
        cf = -(E[0] * Xr + E[1] * Yr)
        for m in range(1, m_max + 1):  # Re(mu_m z'^-m), each term its own small expression
            cf = cf + (mu[m].real * cos(m * th) + mu[m].imag * sin(m * th)) * r ** (-m)
        return cf.Compile()


def self_check():
    E = (-1 / 150.0, 0.0)
    worst = 0.0
    for s0, s1 in ((1e-6, 1e-6), (1e-3, 1e-3), (1e-1, 1e-1), (1e-1, 1e-6)):
        for gap in (2.0, 0.1, 0.01):
            for ang in (0.0, 0.7):
                a0, a1 = 4.5, 9.0
                d = a0 + a1 + gap
                c0 = np.array([70.0, 75.0])
                c1 = c0 + d * np.array([math.cos(ang), math.sin(ang)])
                P = CylinderPair(c0, a0, s0, c1, a1, s1, 1e-4, E)
                # interface conditions at sampled eta on cylinder 1 (xi = xi1) and 0
                eta = np.linspace(0, 2 * np.pi, 37)[:-1]
                for k, xi in ((1, P.xi1), (0, -P.xi0)):
                    w = xi + 1j * eta
                    Sf, dSf = P.disturbance(w)
                    z = P.c / np.tanh(w / 2)
                    phi_f = (-P.Ebar * z + Sf).real
                    dzdw = -P.c / (2 * np.sinh(w / 2) ** 2)
                    jf = (-P.Ebar * dzdw + dSf).real * 1e-4  # sigma_f d phi / d xi
                    wv = w[..., None]
                    if k == 1:
                        Si = (P.gamma * np.exp(-P.n * wv)).sum(-1)
                        dSi = (-P.n * P.gamma * np.exp(-P.n * wv)).sum(-1)
                        sk = s1
                    else:
                        Si = (P.lam * np.exp(P.n * wv)).sum(-1)
                        dSi = (P.n * P.lam * np.exp(P.n * wv)).sum(-1)
                        sk = s0
                    phi_i = Si.real
                    ji = dSi.real * sk
                    dphi = (phi_f - phi_i) - (phi_f - phi_i).mean()
                    scale = abs(E[0]) * (a0 + a1)
                    worst = max(worst, np.abs(dphi).max() / scale, np.abs(jf - ji).max() / (scale * max(1e-4, sk)))
    print(f"interface conditions: largest residual {worst:.1e} (relative)")
    # far apart: the force falls like the dipole-dipole law 4 pi eps K0 K1 a0^2 a1^2 E^2 / d^3
    a = 4.5
    for d in (200.0, 400.0):
        P = CylinderPair((0, 0), a, 1e-1, (d, 0), a, 1e-1, 1e-4, (1e-2, 0))
        K = (1e-1 - 1e-4) / (1e-1 + 1e-4)
        Fd = 4 * math.pi * P.eps * K * K * a**4 * 1e-4 / d**3 * 1e6
        print(f"d = {d:5.0f} µm: series F_x = {P.force_torque(1)[0]:.6e}, dipole law {-Fd:.6e}")


if __name__ == "__main__":
    self_check()
