"""Closed-form theory of plane-strain beams of finite span, what the FE clamped beam is checked on.

Plain numbers in and out, SI units, per metre of depth (plane strain). The formulas, their
sources and what each checks are in docs/theory/beams.md; the references are listed there.

1. **Elastic frequencies.** Euler–Bernoulli with the plane-strain modulus E' = E/(1 − ν²):
   f_n = (β_n ℓ)²/(2π ℓ²) · √(E' h²/(12 ρ)), β_n ℓ the roots of cos βℓ cosh βℓ = 1
   (clamped–clamped, 4.7300, 7.8532, …) or nπ (simply supported). The Timoshenko beam (shear with
   κ = 5/6 and rotary inertia) solved exactly for the same supports gives the thick-beam
   correction.
2. **Rigid-plastic beams under a uniform impulsive velocity V_0** (Jones, *Structural Impact*):
   bending only (Ch. 3), the plastic string (membrane only) and the finite-deflection estimate
   with bending and membrane force together (Ch. 7). λ ≡ ρ V_0² L²/(σ_0 H²) (L half-span,
   H thickness); Jones writes his results with λ_J ≡ m V_0² L²/(M_0 H) = 4λ.
3. **Clamped sandwich beam under a uniform impulse I on the front face** (Fleck & Deshpande 2004):
   stage I v_0 = I/m_f; stage II core crush to a common velocity by momentum sharing, the energy
   lost in the core; stage III the beam's bending and stretching.

Plane-strain flow stress: for a J2 solid in plane strain (ε_zz = 0, σ_zz = σ_xx/2 in the plastic
beam fibres) the axial flow stress is σ_0' = 2σ_y/√3, so M_0 = σ_0' H²/4 and N_0 = σ_0' H per
metre of depth. The functions take σ_0 as given; pass ``plane_strain_flow_stress(σ_y)`` for a
J2 material in plane strain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from ..errors import SandslugError

SUPPORTS = ("clamped", "simple")
YIELD_CURVES = ("circumscribing", "inscribing")
INSCRIBING_FACTOR = 0.618  # square yield curve inscribing M/M0 + (N/N0)^2 = 1 (Jones Ch. 7)
TIMOSHENKO_KAPPA = 5.0 / 6.0  # shear coefficient of a rectangular section


def _positive(**values) -> None:
    for name, v in values.items():
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
            raise SandslugError(f"{name} = {v!r} is not valid: it must be a finite number > 0",
                                field=name)


def _support(support: str) -> str:
    if support not in SUPPORTS:
        raise SandslugError(f"support = {support!r} is not valid: use one of {', '.join(SUPPORTS)}",
                            field="support")
    return support


def _mode(n) -> int:
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise SandslugError(f"n = {n!r} is not valid: the mode number is an integer >= 1",
                            field="n")
    return int(n)


# ---------------------------------------------------------------------------------------------
# 1. elastic frequencies
# ---------------------------------------------------------------------------------------------


def plane_strain_modulus(E: float, nu: float) -> float:
    """E' = E/(1 − ν²): the bending modulus of a beam of unit depth in plane strain."""
    _positive(E=E)
    if not (-1.0 < nu < 0.5):
        raise SandslugError(f"nu = {nu!r} is not valid: Poisson's ratio lies in (-1, 0.5)",
                            field="nu")
    return E / (1.0 - nu * nu)


def clamped_frequency_equation(x) -> np.ndarray:
    """cos x cosh x − 1, written as cos x − 1/cosh x (times cosh x) so that it does not overflow."""
    x = np.asarray(x, dtype=float)
    return np.cos(x) - 1.0 / np.cosh(x)


def clamped_clamped_roots(n_modes: int) -> np.ndarray:
    """β_n ℓ, n = 1 … n_modes: the positive roots of cos βℓ cosh βℓ = 1 (clamped–clamped and
    free–free beams), by Brent's method in the brackets ((n + ½)π ± π/2); β_1ℓ = 4.730040745."""
    n_modes = _mode(n_modes)
    out = np.empty(n_modes)
    for k in range(1, n_modes + 1):
        centre = (k + 0.5) * math.pi
        out[k - 1] = brentq(clamped_frequency_equation, centre - 0.5 * math.pi + 1e-9,
                            centre + 0.5 * math.pi - 1e-9, xtol=1e-14, rtol=1e-15)
    return out


def beam_eigenvalue(n: int, support: str = "clamped") -> float:
    """β_n ℓ: the n-th root of cos βℓ cosh βℓ = 1 (clamped) or nπ (simply supported)."""
    n = _mode(n)
    if _support(support) == "simple":
        return n * math.pi
    return float(clamped_clamped_roots(n)[-1])


def euler_bernoulli_frequency(E: float, nu: float, rho: float, h: float, span: float,
                              n: int = 1, support: str = "clamped") -> float:
    """f_n = (β_n ℓ)²/(2π ℓ²) · √(E' h²/(12 ρ)) in Hz, E' = E/(1 − ν²), ℓ = span (a beam of
    rectangular section h per metre of depth: I = h³/12, A = h). The 5-mm, 200-mm steel beam
    (E = 210 GPa, ν = 0.3, ρ = 8000) rings at 690 Hz clamped and 304 Hz simply supported."""
    _positive(rho=rho, h=h, span=span)
    Ep = plane_strain_modulus(E, nu)
    bl = beam_eigenvalue(n, support)
    return bl * bl / (2.0 * math.pi * span * span) * math.sqrt(Ep * h * h / (12.0 * rho))


def membrane_frequency_shift(a: float, h: float) -> float:
    """f/f_1 − 1 of a simply supported beam with immovable ends ringing in its first mode at
    mid-span amplitude ``a`` (m), depth ``h``: the stretching of the axis pulls the ends, the
    axial force N = (E'A/2ℓ)∫w'² dx stiffens the mode. With w = a q(t) sin(πx/ℓ) the modal
    equation is Duffing's, q̈ + ω_1²(q + β q³) = 0, β = a²/(4r²), r² = h²/12 (Woinowsky-Krieger
    1950), and one-term harmonic balance gives ω/ω_1 = 1 + 3β/8 = 1 + 9a²/(8h²): +2.2 % at
    a = 0.69 mm on h = 5 mm (docs/validation_beams.md)."""
    _positive(a=a, h=h)
    return 9.0 * a * a / (8.0 * h * h)


def _timoshenko_wavenumbers(omega, Ep, kG, rho, r2):
    """(k, q): the propagating and evanescent wavenumbers of a Timoshenko beam at ω, from the
    dispersion relation E' r² k⁴ − ρ r² ω² (1 + E'/κG) k² + ρ ω² (ρ r² ω²/κG − 1) = 0 (below the
    second-spectrum cut-off ω_c = √(κG/(ρ r²)) its roots in k² have opposite signs)."""
    a = Ep * r2
    b = rho * r2 * omega * omega * (1.0 + Ep / kG)
    c = rho * omega * omega * (rho * r2 * omega * omega / kG - 1.0)
    disc = math.sqrt(b * b - 4.0 * a * c)
    return math.sqrt((b + disc) / (2.0 * a)), math.sqrt((disc - b) / (2.0 * a))


def _timoshenko_determinant(omega, span, Ep, kG, rho, r2, support, symmetric):
    """The 2×2 boundary determinant of one symmetry class, origin at mid-span, x = ±ℓ/2.

    w = A cos kx + C cosh qx (symmetric; sin, sinh antisymmetric), and the section rotation ψ
    from κG(w'' − ψ') = −ρ ω² w: ψ = α_k sin kx + α_q sinh qx with α_k = (ρω²/κG − k²)/k,
    α_q = (ρω²/κG + q²)/q (cos → −cos' signs swap for the antisymmetric class). Clamped:
    w = ψ = 0 at x = ℓ/2; simply supported: w = M ∝ ψ' = 0."""
    k, q = _timoshenko_wavenumbers(omega, Ep, kG, rho, r2)
    s = rho * omega * omega / kG
    ak, aq = (s - k * k) / k, (s + q * q) / q
    x = 0.5 * span
    ck, sk, chq, shq = math.cos(k * x), math.sin(k * x), math.cosh(q * x), math.sinh(q * x)
    if symmetric:      # w even: cos, cosh; ψ odd: ak sin, aq sinh
        w_row = (ck, chq)
        psi_row = (ak * sk, aq * shq) if support == "clamped" else (ak * k * ck, aq * q * chq)
    else:              # w odd: sin, sinh; ψ even: −ak cos, aq cosh
        w_row = (sk, shq)
        psi_row = (-ak * ck, aq * chq) if support == "clamped" else (ak * k * sk, aq * q * shq)
    return (w_row[0] * psi_row[1] - w_row[1] * psi_row[0]) / chq


def timoshenko_frequency(E: float, nu: float, rho: float, h: float, span: float, n: int = 1,
                         support: str = "clamped", kappa: float = TIMOSHENKO_KAPPA) -> float:
    """The n-th natural frequency (Hz) of the plane-strain Timoshenko beam (shear deformation with
    coefficient κ, rotary inertia ρ I), from the exact boundary determinant (mode n is symmetric
    for odd n), bracketed below the Euler–Bernoulli frequency. Bending modulus E', shear modulus
    G = E/(2(1 + ν)). For ℓ = 0.2 m, h = 5 mm steel, clamped: 0.47 % below Euler–Bernoulli."""
    n = _mode(n)
    _support(support)
    _positive(kappa=kappa)
    f_eb = euler_bernoulli_frequency(E, nu, rho, h, span, n, support)
    Ep, kG, r2 = plane_strain_modulus(E, nu), kappa * E / (2.0 * (1.0 + nu)), h * h / 12.0
    w_cut = math.sqrt(kG / (rho * r2))
    w_eb = 2.0 * math.pi * f_eb
    hi = min(w_eb * (1.0 + 1e-9), w_cut * (1.0 - 1e-9))
    sym = n % 2 == 1
    fun = lambda w: _timoshenko_determinant(w, span, Ep, kG, rho, r2, support, sym)  # noqa: E731
    # the n-th root is the largest root below ω_EB of its symmetry class: scan down from ω_EB
    grid = np.linspace(hi, 0.3 * hi, 400)
    vals = [fun(w) for w in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa == 0.0:
            return a / (2.0 * math.pi)
        if fa * fb < 0.0:
            return brentq(fun, b, a, xtol=1e-12, rtol=1e-14) / (2.0 * math.pi)
    raise SandslugError(f"no Timoshenko root below the Euler–Bernoulli frequency for h = {h!r}, "
                        f"span = {span!r}: the beam is too thick for beam theory (h/span < 0.2)",
                        field="h")


# ---------------------------------------------------------------------------------------------
# 2. rigid-plastic beams under a uniform impulsive velocity (Jones, Structural Impact)
# ---------------------------------------------------------------------------------------------


def plane_strain_flow_stress(sigma_y: float) -> float:
    """σ_0' = 2σ_y/√3: the axial flow stress of a J2 (von Mises) solid in plane strain."""
    _positive(sigma_y=sigma_y)
    return 2.0 * sigma_y / math.sqrt(3.0)


def impulse_parameter(rho: float, V0: float, L: float, sigma_0: float, H: float) -> float:
    """λ = ρ V_0² L²/(σ_0 H²), L the half-span, H the thickness (Jones's λ_J = m V_0² L²/(M_0 H)
    with m = ρH, M_0 = σ_0 H²/4 is 4λ)."""
    _positive(rho=rho, V0=V0, L=L, sigma_0=sigma_0, H=H)
    return rho * V0 * V0 * L * L / (sigma_0 * H * H)


def _lam(lam) -> float:
    _positive(lam=lam)
    return float(lam)


def wf_bending_only(lam: float, support: str = "clamped") -> float:
    """W_f/H of the rigid-perfectly-plastic beam in bending only (infinitesimal deflections,
    Jones Ch. 3; travelling hinges from the supports to mid-span, then a stationary hinge):
    W_f = m V_0² L²/(6 M_0) clamped, m V_0² L²/(3 M_0) simply supported, i.e. 2λ/3 and 4λ/3."""
    lam = _lam(lam)
    return (2.0 / 3.0 if _support(support) == "clamped" else 4.0 / 3.0) * lam


def wf_membrane(lam: float) -> float:
    """W_f/H = √λ of the rigid-plastic string (membrane force N_0 only, axially restrained ends,
    either support): m ẅ = N_0 w'' is the wave equation with c = √(σ_0/ρ); the hinges run in from
    the supports at c and the whole span stops at t = L/c with a triangle of height V_0 L/c."""
    return math.sqrt(_lam(lam))


def wf_jones(lam: float, support: str = "clamped", yield_curve: str = "circumscribing") -> float:
    """W_f/H with bending and membrane force together, Jones's approximate method (Ch. 7): the
    static collapse profile w = W(1 − |x|/L), its initial velocity 3V_0/2 from the angular momentum
    about a support, the square yield curve |M| = M_0, |N| = N_0 (circumscribing the exact
    M/M_0 + (N/N_0)² = 1; ``inscribing`` scales M_0, N_0 by 0.618) and the rate equation
    (2mL/3) Ẅ = −D/Ẇ with D = (4M_0/L)(1 + 2W/H)Ẇ clamped, (2M_0/L)(1 + 4W/H)Ẇ simple:

        clamped:  W_f/H = ½ [(1 + 3λ_J/4)^½ − 1],   simple:  W_f/H = ¼ [(1 + 3λ_J)^½ − 1],

    λ_J = 4λ. Small λ: 9/8 of the bending-only result; large λ: √3/2 of the string's."""
    lam = _lam(lam)
    if yield_curve not in YIELD_CURVES:
        raise SandslugError(f"yield_curve = {yield_curve!r} is not valid: use one of "
                            f"{', '.join(YIELD_CURVES)}", field="yield_curve")
    lam_j = 4.0 * lam / (INSCRIBING_FACTOR if yield_curve == "inscribing" else 1.0)
    if _support(support) == "clamped":
        return 0.5 * (math.sqrt(1.0 + 0.75 * lam_j) - 1.0)
    return 0.25 * (math.sqrt(1.0 + 3.0 * lam_j) - 1.0)


@dataclass(frozen=True)
class ImpulsiveBeam:
    """A rigid-plastic beam of span 2L under a uniform impulsive velocity V_0 (per metre depth)."""

    lam: float            # ρ V_0² L²/(σ_0 H²)
    M0: float             # σ_0 H²/4, N m/m
    N0: float             # σ_0 H, N/m
    kinetic_energy: float  # ½ ρ H (2L) V_0², J/m: all of it is plastic work in the exact theories
    W_bending: float      # m, bending only (Jones Ch. 3)
    T_bending: float      # s, its response time: m V_0 L²/(4M_0) clamped, /(2M_0) simple
    W_membrane: float     # m, the plastic string
    T_membrane: float     # s, L/c, c = √(σ_0/ρ)
    W_jones: float        # m, bending + membrane, Jones's approximate method (circumscribing)
    W_jones_inscribing: float
    T_jones: float        # s, the approximate method's response time
    mode_energy: float    # J/m, ¾ of the kinetic energy: what the approximate method dissipates


def impulsive_beam(rho: float, V0: float, L: float, H: float, sigma_0: float,
                   support: str = "clamped") -> ImpulsiveBeam:
    """All three rigid-plastic estimates of one impulsively loaded beam, dimensional.

    Response time of the approximate method: with u = W + H/2 (clamped) or W + H/4 (simple), the
    rate equation is ü = −ω² u, ω² = 12 M_0/(m L² H), so T = arctan(Ẇ_0/(ω u_0))/ω, i.e.
    (m L² H/(12 M_0))^½ arctan((3λ_J/4)^½) clamped, arctan((3λ_J)^½) simple; at small λ it
    equals the bending-only response time exactly."""
    support = _support(support)
    lam = impulse_parameter(rho, V0, L, sigma_0, H)
    m, M0, N0 = rho * H, sigma_0 * H * H / 4.0, sigma_0 * H
    c = math.sqrt(sigma_0 / rho)
    omega = math.sqrt(12.0 * M0 / (m * L * L * H))
    u0 = 0.5 * H if support == "clamped" else 0.25 * H
    return ImpulsiveBeam(
        lam=lam, M0=M0, N0=N0, kinetic_energy=rho * H * L * V0 * V0,
        W_bending=H * wf_bending_only(lam, support),
        T_bending=m * V0 * L * L / ((4.0 if support == "clamped" else 2.0) * M0),
        W_membrane=H * wf_membrane(lam), T_membrane=L / c,
        W_jones=H * wf_jones(lam, support),
        W_jones_inscribing=H * wf_jones(lam, support, "inscribing"),
        T_jones=math.atan(1.5 * V0 / (omega * u0)) / omega,
        mode_energy=0.75 * rho * H * L * V0 * V0)


def square_yield_work(W: float, L: float, H: float, sigma_0: float, support: str = "clamped",
                      factor: float = 1.0) -> float:
    """∫_0^W D/Ẇ dW of the square yield curve (factor·M_0, factor·N_0) on the collapse profile:
    (4M_0/L)(W + W²/H) clamped, (2M_0/L)(W + 2W²/H) simply supported, J/m."""
    _positive(L=L, H=H, sigma_0=sigma_0, factor=factor)
    M0 = factor * sigma_0 * H * H / 4.0
    if _support(support) == "clamped":
        return 4.0 * M0 / L * (W + W * W / H)
    return 2.0 * M0 / L * (W + 2.0 * W * W / H)


# ---------------------------------------------------------------------------------------------
# 3. clamped sandwich beams under a uniform impulse (Fleck & Deshpande 2004)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CoreCompression:
    """Stage II of a sandwich struck on its front face (per unit area of beam)."""

    v0: float          # front face velocity after stage I, I/m_f
    v1: float          # common velocity of faces and core, I/(m_f + m_c + m_b)
    U_lost: float      # kinetic energy lost, J/m²: ½ m_f v_0² (m_c + m_b)/(m_f + m_c + m_b)
    eps_c: float       # core compressive strain, min(U_lost/(σ_c c), ε_D)
    densified: bool    # U_lost > σ_c ε_D c: the core locks before the faces share one velocity
    U_core: float      # σ_c ε_c c: dissipated by crushing at the plateau stress
    U_lockup: float    # U_lost − U_core: lost when the densified core locks (plastic impact)
    T_II: float        # s, duration with a massless core: v_0 m_f m_b/(σ_c (m_f + m_b)), or
    #                    the time to reach ε_D when the core densifies


def core_compression(I: float, m_f: float, m_c: float, m_b: float, sigma_c: float, c: float,
                     eps_D: float) -> CoreCompression:
    """Stage II (Fleck & Deshpande 2004): momentum sharing between the faces and the core.

    Derivation (first principles; the supports carry no load over this short stage). The front
    face leaves stage I at v_0 = I/m_f; core and back face are at rest. The only forces are
    internal, so momentum is conserved and the end state, all three moving together, has
    v_1 = I/(m_f + m_c + m_b). The kinetic energy lost,
        U_lost = I²/(2 m_f) − I²/(2 (m_f + m_c + m_b)) = ½ m_f v_0² (m_c + m_b)/(m_f + m_c + m_b),
    is the plastic work of the core; crushing at the plateau σ_c over the strain ε_c gives
    σ_c ε_c c = U_lost, i.e. ε_c = U_lost/(σ_c c), valid while ε_c ≤ ε_D. Beyond it the core
    densifies (ε_c = ε_D) and the rest of U_lost goes in the lock-up (a perfectly plastic impact of
    the faces through the densified core), the final velocity still v_1. With a massless core
    the relative velocity falls at σ_c (1/m_f + 1/m_b), hence T_II = v_0 m_f m_b/(σ_c (m_f + m_b))
    and the crush v_0 T_II/2 = U_lost/σ_c (consistent)."""
    _positive(I=I, m_f=m_f, m_b=m_b, sigma_c=sigma_c, c=c, eps_D=eps_D)
    if not (math.isfinite(m_c) and m_c >= 0):
        raise SandslugError(f"m_c = {m_c!r} is not valid: the core's areal mass is >= 0",
                            field="m_c")
    if eps_D > 1:
        raise SandslugError(f"eps_D = {eps_D!r} is not valid: a strain in (0, 1]", field="eps_D")
    v0 = I / m_f
    M = m_f + m_c + m_b
    U_lost = 0.5 * m_f * v0 * v0 * (m_c + m_b) / M
    eps = U_lost / (sigma_c * c)
    densified = eps > eps_D
    eps_c = min(eps, eps_D)
    rate = sigma_c * (1.0 / m_f + 1.0 / m_b)
    T_full = v0 / rate
    if densified and v0 * v0 > 2.0 * rate * eps_D * c:  # crush ε_D c = v_0 t − ½ rate t² first
        T = (v0 - math.sqrt(v0 * v0 - 2.0 * rate * eps_D * c)) / rate
    else:
        T = T_full
    return CoreCompression(v0=v0, v1=I / M, U_lost=U_lost, eps_c=eps_c, densified=densified,
                           U_core=sigma_c * eps_c * c, U_lockup=U_lost - sigma_c * eps_c * c,
                           T_II=T)


def sandwich_resistance(W: float, L: float, F_f: float, F_b: float, d: float,
                        support: str = "clamped") -> float:
    """D/Ẇ (N/m) of a sandwich of two thin faces (axial strengths F_f, F_b in N/m, centroids a
    distance d apart, the core without axial strength) on the collapse profile w = W(1 − |x|/L).

    Each face's elongation rate at a hinge is ė = ė_mid ± θ̇ d/2; the faces are plastic at ±F, so
    the hinge dissipates F_f|ė_f| + F_b|ė_b|. Clamped: hinges at both supports (rotation θ̇ = Ẇ/L)
    and at mid-span (2θ̇); each face, held at both ends, must stretch at 2WẆ/L in all; the split
    between the hinges minimises the (convex, piecewise linear) dissipation, so the minimum lies
    at a break point. Simply supported (pinned at the mid-plane): the mid-span hinge alone, the
    mid-plane stretching at 2WẆ/L. Equal faces (F, M_0 = F d, N_0 = 2F): D/Ẇ = (4/L) max(M_0,
    N_0 W/2) clamped and (2/L) max(M_0, N_0 W) simple — the thin-face section's linear yield
    curve |M|/M_0 + |N|/N_0 = 1, and the monolithic beam's pattern with W/H → W/d."""
    _positive(L=L, d=d)
    if F_f < 0 or F_b < 0 or W < 0:
        raise SandslugError("face strengths and the deflection must be >= 0", field="W")
    a = d / (2.0 * L)       # ė_b − ė_f at a hinge of unit rotation rate, per unit Ẇ: θ̇ d / Ẇ
    S = 2.0 * W / L         # each face's (clamped) or the mid-plane's (simple) stretch rate / Ẇ
    if _support(support) == "simple":
        return F_f * abs(S - 2.0 * a) + F_b * abs(S + 2.0 * a)
    # clamped: x = the front face's stretch at each support hinge; mid-span gets S − 2x.
    # support hinges: ė_f = x, ė_b = x − 2a (hogging); mid-span: ė_f = S − 2x, ė_b = S − 2x + 4a

    def cost(x):
        m = S - 2.0 * x
        return 2.0 * (F_f * abs(x) + F_b * abs(x - 2.0 * a)) + F_f * abs(m) + F_b * abs(m + 4.0 * a)

    return min(cost(x) for x in (0.0, 2.0 * a, 0.5 * S, 0.5 * S + 2.0 * a))


@dataclass(frozen=True)
class SandwichBeam:
    """The three stages of a sandwich beam of span 2L under a uniform impulse I (per unit area)."""

    stage2: CoreCompression
    m: float           # kg/m², areal mass of the beam (faces + core)
    M0: float          # N m/m, F d with F the weaker face's strength
    N0: float          # N/m, F_f + F_b
    kinetic_energy_III: float  # ½ m v_1² (2L), J/m: the plastic work of stage III
    W_string: float    # m, the plastic string: v_1 L √(m/N_0)
    T_III: float       # s, the string's response time L √(m/N_0)
    W: float           # m, bending + stretching energy balance on the collapse profile
    W_bending: float   # m, the bending-only value (W ≪ d) of the same balance
    core_crush: float  # m, ε_c c


def sandwich_beam(I: float, L: float, h: float, c: float, rho_f: float, sigma_f: float,
                  rho_c: float, sigma_c: float, eps_D: float, h_b: float | None = None,
                  support: str = "clamped") -> SandwichBeam:
    """Fleck & Deshpande (2004) three-stage estimate, the impulse I (Pa s) given (stage I's
    fluid–structure interaction is not modelled: all of I goes to the front face).

    Stage II: ``core_compression`` with m_f = ρ_f h, m_c = ρ_c c, m_b = ρ_f h_b.
    Stage III: the beam (areal mass m = m_f + m_c + m_b) starts at the uniform velocity v_1 and is
    stopped by bending and stretching of the faces (flow stress σ_f; pass the plane-strain value),
    the core crushed by ε_c (face centroids d = c(1 − ε_c) + (h + h_b)/2 apart). The kinetic energy
    K = m v_1² L is all plastic work: ∫_0^W D/Ẇ dW = K with ``sandwich_resistance``, which for
    W ≫ d is the plastic string's W = v_1 L √(m/N_0) exactly, and for W ≪ d is K L/(4 M_0)
    (clamped), 3/2 of the travelling-hinge bending solution (the profile is not triangular in
    the early stage). These stage III formulas are derived here on the paper's assumptions; they
    are not transcribed from the paper (see docs/theory/beams.md)."""
    h_b = h if h_b is None else h_b
    _positive(I=I, L=L, h=h, h_b=h_b, c=c, rho_f=rho_f, sigma_f=sigma_f, rho_c=rho_c,
              sigma_c=sigma_c, eps_D=eps_D)
    support = _support(support)
    m_f, m_c, m_b = rho_f * h, rho_c * c, rho_f * h_b
    s2 = core_compression(I, m_f, m_c, m_b, sigma_c, c, eps_D)
    m = m_f + m_c + m_b
    K = m * s2.v1 * s2.v1 * L
    F_f, F_b = sigma_f * h, sigma_f * h_b
    d = c * (1.0 - s2.eps_c) + 0.5 * (h + h_b)
    N0 = F_f + F_b
    R = lambda W: sandwich_resistance(W, L, F_f, F_b, d, support)  # noqa: E731
    work = lambda W: _work(R, W, d)  # noqa: E731
    hi = d
    while work(hi) < K:
        hi *= 2.0
    W = brentq(lambda w: work(w) - K, 0.0, hi, xtol=1e-15 * max(hi, 1.0), rtol=1e-13)
    R0 = R(0.0)
    return SandwichBeam(stage2=s2, m=m, M0=min(F_f, F_b) * d, N0=N0, kinetic_energy_III=K,
                        W_string=s2.v1 * L * math.sqrt(m / N0), T_III=L * math.sqrt(m / N0),
                        W=W, W_bending=K / R0, core_crush=s2.eps_c * c)


def _work(R, W: float, d: float) -> float:
    """∫_0^W R dW of the piecewise-linear resistance R (kinks near multiples of d/2), by adaptive
    quadrature told where the kinks are."""
    if W <= 0.0:
        return 0.0
    pts = [k * 0.5 * d for k in range(1, 9) if k * 0.5 * d < W]
    return quad(R, 0.0, W, points=pts or None, limit=200, epsabs=0.0, epsrel=1e-12)[0]
