"""The foam core of §3.2: decoupled orthotropic over-stress plasticity, Eqs (3.7)–(3.12).

Isotropic elasticity (Eq. 3.11, :func:`.elastic.predictor`); each stress component i flows on its
own once |σ_i| exceeds its strength Y_i (Eq. 3.9), η ε̇^p_i = (|σ_i| − Y_i) sign σ_i. All strengths
are Y_i = σ_c ("isotropic plastic response"); only the transverse component 2 hardens once its
compressive plastic strain exceeds ε_D (densification): linearly with the plastic modulus H_t, or,
with H_t = ∞, it **locks**: no further compressive plastic flow of component 2, the densified core
responds elastically at E_c (docs/paper-notes.md C10; :func:`foam`). The update is implicit
(backward Euler per component, stable for any η/E_c against dt); the normal components are coupled
through the elasticity and solved by Gauss–Seidel sweeps.

**Full compaction** (issue 24; not in the paper): once the foam's relative volume J = V/V_0 falls
below J_f, the relative volume at which its density reaches the cell-wall solid's (ρ_c/J_f = ρ_s),
the compacted cell walls carry a pressure in parallel with the skeleton above,
p_s = E_c (1/J − 1/J_f) (:func:`compaction_pressure`), which grows without bound as J → 0: the
element cannot be crushed through zero volume by a finite load, whatever E_t. Its bulk tangent
at J_f, E_c/J_f, is the softest solid the foam's own modulus allows (a cellular solid's modulus is
at most ρ̄ E_s), and its wave speed √(E_c/ρ_c) is the foam's; J_f defaults to Gibson & Ashby's
ρ̄ = (1 − ε_D)/1.4 (docs/theory/fe.md, "Full compaction"). J is read from the law's own state:
tr σ_skeleton/(3K) + tr ε^p = Σ tr D dt = ln J (the predictor and the return change tr σ by
3K times the trace of their strain increments; rotations keep it).

History: the plastic strains (ε^p_11, ε^p_22, ε^p_33, γ^p_12) in ``hist[e, H_EPS:H_EPS + 4]``,
the compaction pressure p_s of σ^n in ``hist[e, H_PS]`` (σ = σ_skeleton − p_s I).
The foam's orthotropic axes stay aligned with the global axes (the plates barely rotate).
"""

from __future__ import annotations

import math

import numba as nb

from ...errors import SandslugError
from .layout import E, H_EPS, K0, K_LAM, K_MU, N_EPS, P0, Material, check_elastic, material

LAW_ID = 1
NAME = "foam"
# parameter columns of the material table
Y = P0  # strength Y_i = σ_c of every component (Eq. 3.9)
EPS_D = P0 + 1  # densification threshold of −ε^p_22, as a logarithmic strain: −ln(1 − ε_D)
H_T = P0 + 2  # plastic hardening modulus beyond ε_D, dY_2/d(−ε^p_22); inf: lock-up (:func:`foam`)
ETA = P0 + 3  # viscosity η (Pa s) of the over-stress law (3.9)
LNJ_F = P0 + 4  # ln J_f, the relative volume of full compaction (−inf: none; :func:`foam`)
I3K = P0 + 5  # 1/(3K) = (1 − 2ν_c)/E_c, the bulk compliance (ln J from the stress: log_volume)
# per-call constants: η/dt and the backward-Euler denominators 1/(C_nn + η/dt),
# 1/(C_nn + η/dt + H_t), 1/(μ + η/dt); 1/J_f (0: no compaction)
KD, IKN, IKNH, IKS, IJF = K0, K0 + 1, K0 + 2, K0 + 3, K0 + 4
N_CON = 5
H_PS = H_EPS + N_EPS  # history: the compaction pressure p_s of the stress σ^n (Pa)
N_HIST = N_EPS + 1
# Gibson & Ashby's densification strain of a foam, ε_D = 1 − 1.4 ρ̄ (Cellular Solids, 2nd ed.,
# §5.3): the default relative density ρ̄ = J_f = (1 − ε_D)/1.4 of full compaction
GIBSON_ASHBY = 1.4
CRUSHES = True  # the critical dt allows for elements crushed towards ε_D
# how E_t (the paper's "tangent modulus" beyond ε_D) becomes the plastic modulus H_t
HARDENING = ("tangent", "plastic")


def foam(
    density: float, modulus: float, poisson: float, sigma_c: float, eps_D: float,
    E_t: float, eta: float, name: str = "foam", hardening: str = "tangent",
    compaction: float | None = None,
) -> Material:
    """The core of §3.2: isotropic elasticity (Eq. 3.11), over-stress plasticity per component (3.9).

    All strengths are Y_i = σ_c; only the transverse component hardens beyond the compressive
    plastic strain ε_D. The paper gives the hardening as "a very large tangent modulus
    E_t = 0.1E" with E = 210 GPa, i.e. 21 GPa ≥ E_c (docs/paper-notes.md C10). ``hardening``
    says how E_t is read:

    * ``"tangent"`` (default): E_t is the slope of the uniaxial-stress curve beyond ε_D, so the
      plastic modulus is H_t = E_c E_t / (E_c − E_t) (then E_c H_t/(E_c + H_t) = E_t). An
      elastic–plastic solid's tangent cannot exceed its elastic modulus: **E_t ≥ E_c (including
      ∞) is elastic lock-up** (H_t = ∞, the limit E_t → E_c): once −ε^p_22 reaches ε_D,
      component 2 flows no further in compression and the densified core responds elastically
      at E_c (its other components still flow at σ_c; it may still flow in tension).
    * ``"plastic"``: E_t is the plastic hardening slope itself, H_t = dY_2/d(−ε^p_22) = E_t (any
      E_t ≥ 0; ∞ is lock-up); the uniaxial tangent is then E_c E_t/(E_c + E_t) < E_c.

    Strain measure: the kernel's strains are integrals of the rate of deformation D (logarithmic
    in uniaxial strain). ε_D is the paper's *nominal* densification strain (the lumped model's
    Δc/c of fully crushed foam, Eqs 2.3, 2.5), so the threshold stored is −ln(1 − ε_D): the foam
    densifies when it is crushed to (1 − ε_D) of its thickness. H_t is per unit logarithmic
    plastic strain.

    ``compaction``: J_f, the relative volume V/V_0 at which the cell walls are fully compacted
    (the relative density ρ_c/ρ_s of the foam); below it the compaction pressure
    p_s = E_c (1/J − 1/J_f) of the module docstring. None (default): Gibson & Ashby's
    (1 − ε_D)/1.4; 0: none (the law of the paper, which a soft E_t lets crush through zero
    volume). It must lie below the densified volume 1 − ε_D.
    """
    check_elastic(density, modulus, poisson)
    if not (sigma_c >= 0 and math.isfinite(sigma_c)):
        raise SandslugError(f"sigma_c = {sigma_c!r} must be >= 0", "sigma_c")
    if not (0 < eps_D < 1):
        raise SandslugError(f"eps_D = {eps_D!r} must lie in (0, 1)", "eps_D")
    if not (E_t >= 0):  # inf passes: lock-up
        raise SandslugError(f"E_t = {E_t!r} must be >= 0 (inf: lock-up)", "hardening_modulus")
    if not (eta >= 0 and math.isfinite(eta)):
        raise SandslugError(f"eta = {eta!r} must be >= 0", "core_viscosity")
    H = plastic_modulus(modulus, E_t, hardening)
    J_f = full_compaction(eps_D) if compaction is None else compaction
    if not (0 <= J_f < 1.0 - eps_D):
        raise SandslugError(f"compaction = {J_f!r} must lie in [0, 1 - eps_D = {1 - eps_D:g}) "
                            f"(the relative volume of full compaction; 0: none)", "compaction")
    return material(name, density, modulus, poisson, LAW_ID,
                    (sigma_c, -math.log(1.0 - eps_D), H, eta,
                     math.log(J_f) if J_f > 0 else -math.inf, (1.0 - 2.0 * poisson) / modulus))


def full_compaction(eps_D: float) -> float:
    """J_f of a foam of nominal densification strain ε_D by Gibson & Ashby's ε_D = 1 − 1.4 ρ̄:
    (1 − ε_D)/1.4, the relative volume at which its density reaches the cell-wall solid's."""
    return (1.0 - eps_D) / GIBSON_ASHBY


def compaction_volume(row) -> float:
    """J_f of a foam material row (0: no compaction)."""
    return math.exp(float(row[LNJ_F]))


def plastic_modulus(E_c: float, E_t: float, hardening: str = "tangent") -> float:
    """H_t of :func:`foam` from E_t under the reading ``hardening`` (math.inf: lock-up)."""
    if hardening == "plastic":
        return float(E_t)
    if hardening != "tangent":
        raise SandslugError(f"hardening = {hardening!r} must be one of {', '.join(HARDENING)}",
                            "hardening_law")
    if E_t >= E_c:
        return math.inf
    return E_c * E_t / (E_c - E_t)


def locks(row) -> bool:
    """Whether a foam material row locks at ε_D (H_t = ∞)."""
    return math.isinf(row[H_T])


@nb.njit(cache=True, inline="always", error_model="numpy")
def prepare(mtab, k, dt, mcon):
    """η/dt and the backward-Euler denominators of material k (λ, μ already in mcon)."""
    lam = mcon[k, K_LAM]
    mu = mcon[k, K_MU]
    kd = mtab[k, ETA] / dt
    mcon[k, KD] = kd
    mcon[k, IKN] = 1.0 / (lam + 2.0 * mu + kd)
    mcon[k, IKNH] = 1.0 / (lam + 2.0 * mu + kd + mtab[k, H_T])
    mcon[k, IKS] = 1.0 / (mu + kd)
    mcon[k, IJF] = math.exp(-mtab[k, LNJ_F])


@nb.njit(cache=True, inline="always", error_model="numpy")
def log_volume(s11, s22, s33, mtab, k, hist, e):
    """ln J of element e from its skeleton stress and plastic strains (module docstring):
    tr σ/(3K) + tr ε^p, 1/(3K) = (1 − 2ν)/E."""
    return ((s11 + s22 + s33) * mtab[k, I3K]
            + hist[e, H_EPS] + hist[e, H_EPS + 1] + hist[e, H_EPS + 2])


@nb.njit(cache=True, inline="always", error_model="numpy")
def compaction_pressure(E_c, ijf, lnj):
    """p_s = E_c (1/J − 1/J_f) for J < J_f (``ijf`` = 1/J_f), else 0."""
    q = math.exp(-lnj)
    if q > ijf:
        return E_c * (q - ijf)
    return 0.0


@nb.njit(cache=True, inline="always", error_model="numpy")
def compaction_energy(E_c, lnjf, p):
    """The energy the compaction pressure p (> 0) has stored per unit initial volume,
    ∫_J^{J_f} p_s dJ' = E_c (ln r − 1 + 1/r), r = J_f/J = 1 + p J_f/E_c (0 for p = 0)."""
    if p == 0.0:
        return 0.0
    x = p * math.exp(lnjf) / E_c
    return E_c * (math.log1p(x) - x / (1.0 + x))


@nb.njit(cache=True, inline="always", error_model="numpy")
def compaction_tangent(mtab, k, J):
    """The compaction pressure's tangent −dp_s/d ln J = E_c/J at relative volume J < J_f (what
    the critical dt adds to the constrained modulus), else 0."""
    if J > 0.0 and math.log(J) < mtab[k, LNJ_F]:
        return mtab[k, E] / J
    return 0.0


@nb.njit(cache=True, inline="always", error_model="numpy")
def _flow(se, ep, ik, ikH, Y0, epsD, H, hard):
    """Backward-Euler over-stress flow of one component (Eq. 3.9), given its stress ``se``
    with no plastic increment of its own this step: the signed increment Δε^p.

    |σ| − C_ii λ − Y(ε^p + Δε^p) = (η/dt) λ, λ = |Δε^p|, Y piecewise linear (hardening H beyond
    the compressive plastic strain ε_D when ``hard``). ``ik`` = 1/(C_ii + η/dt),
    ``ikH`` = 1/(C_ii + η/dt + H) (per material, precomputed: no division here). H = ∞: lock-up,
    the compressive increment is capped at ε_D − κ (the bound of the convex problem)."""
    a = abs(se)
    if hard and se < 0.0 and math.isinf(H):
        # lock-up: Y_2 = ∞ beyond ε_D, so the compressive flow stops exactly there
        kap = -ep
        if kap >= epsD or a <= Y0:
            return 0.0
        lam = (a - Y0) * ik
        if kap + lam > epsD:
            lam = epsD - kap
        return -lam
    if hard and se < 0.0:
        kap = -ep
        if kap > epsD:
            Ycur = Y0 + H * (kap - epsD)
        else:
            Ycur = Y0
        if a <= Ycur:
            return 0.0
        if kap >= epsD:
            lam = (a - Ycur) * ikH
        else:
            lam = (a - Y0) * ik
            if kap + lam > epsD:
                lam = (a - Y0 + H * (epsD - kap)) * ikH
        return -lam
    if a <= Y0:
        return 0.0
    lam = (a - Y0) * ik
    if se > 0.0:
        return lam
    return -lam


@nb.njit(cache=True, inline="always")
def yields(t11, t22, t33, t12, mtab, k, hist, e):
    """Whether any component of the elastic trial stress exceeds its strength (Eq. 3.9), or the
    element is (or comes) below its full compaction J_f (the compaction pressure to update)."""
    if hist[e, H_PS] != 0.0:
        return True
    Y0 = mtab[k, Y]
    epsD = mtab[k, EPS_D]
    H = mtab[k, H_T]
    ep2 = hist[e, H_EPS + 1]
    Y2 = Y0
    if t22 < 0.0 and -ep2 > epsD:
        Y2 = Y0 + H * (-ep2 - epsD)
    if abs(t11) > Y0 or abs(t22) > Y2 or abs(t33) > Y0 or abs(t12) > Y0:
        return True
    return log_volume(t11, t22, t33, mtab, k, hist, e) < mtab[k, LNJ_F]


@nb.njit(cache=True, inline="always", error_model="numpy")
def flow(t11, t22, t33, t12, mtab, mcon, k, hist, e):
    """The implicit over-stress return of a trial stress that :func:`yields` (interface of the
    registry): the new stress, the plastic and viscous work per unit volume of the step and
    whether the element flowed; updates the plastic strains in ``hist[e]``.

    Decoupled over-stress plasticity (3.9), implicit per component, the normal components
    coupled through the isotropic elasticity (3.11): Gauss–Seidel on the convex backward-Euler
    problem (converges: C is diagonally dominant for ν_c < 1/3 and each sweep minimises exactly
    along one component).

    The stress it is given and returns is the total σ = σ_skeleton − p_s I: the skeleton's trial
    stress is ``t + p_s^n`` (p_s^n in ``hist[e, H_PS]``), it flows as above, and p_s^{n+1} of
    the state's ln J (:func:`log_volume`, which the return leaves unchanged) is subtracted and
    stored. The plastic work is the skeleton's; p_s is elastic (its energy:
    :func:`compaction_energy`)."""
    ps0 = hist[e, H_PS]
    if ps0 != 0.0:
        t11 += ps0
        t22 += ps0
        t33 += ps0
    lnj = log_volume(t11, t22, t33, mtab, k, hist, e)
    lam = mcon[k, K_LAM]
    mu = mcon[k, K_MU]
    Y0 = mtab[k, Y]
    epsD = mtab[k, EPS_D]
    H = mtab[k, H_T]
    kd = mcon[k, KD]
    ik = mcon[k, IKN]
    ikH = mcon[k, IKNH]
    e1 = hist[e, H_EPS]
    e2 = hist[e, H_EPS + 1]
    e3 = hist[e, H_EPS + 2]
    # the first sweep from p = 0 written out (t − λ·0 is t and |q − 0| is |q| here: a stress
    # that differs from t only in the sign of a zero flows by 0 either way), then the rest
    p1 = _flow(t11, e1, ik, ikH, Y0, epsD, H, False)
    p2 = _flow(t22 - lam * p1, e2, ik, ikH, Y0, epsD, H, True)
    p3 = _flow(t33 - lam * (p1 + p2), e3, ik, ikH, Y0, epsD, H, False)
    ch = abs(p1) + abs(p2) + abs(p3)
    if not (ch <= 1e-15 + 1e-13 * ch
            or (p1 == 0.0 and p3 == 0.0 and abs(t11 - lam * p2) <= Y0)):
        for it in range(59):
            q1 = _flow(t11 - lam * (p2 + p3), e1, ik, ikH, Y0, epsD, H, False)
            q2 = _flow(t22 - lam * (q1 + p3), e2, ik, ikH, Y0, epsD, H, True)
            q3 = _flow(t33 - lam * (q1 + q2), e3, ik, ikH, Y0, epsD, H, False)
            ch = abs(q1 - p1) + abs(q2 - p2) + abs(q3 - p3)
            p1 = q1
            p2 = q2
            p3 = q3
            if ch <= 1e-15 + 1e-13 * (abs(p1) + abs(p2) + abs(p3)):
                break
            if q1 == 0.0 and q3 == 0.0 and abs(t11 - lam * q2) <= Y0:
                break  # only component 2 flows: q2 is exact and 1, 3 stay elastic
    pg = _flow(t12, hist[e, H_EPS + 3], mcon[k, IKS], mcon[k, IKS], Y0, epsD, H, False)
    ptr = p1 + p2 + p3
    t11 -= lam * ptr + 2.0 * mu * p1
    t22 -= lam * ptr + 2.0 * mu * p2
    t33 -= lam * ptr + 2.0 * mu * p3
    t12 -= mu * pg
    wp = 0.0
    wv = 0.0
    flowed = False
    if p1 != 0.0 or p2 != 0.0 or p3 != 0.0 or pg != 0.0:
        hist[e, H_EPS] = e1 + p1
        hist[e, H_EPS + 1] = e2 + p2
        hist[e, H_EPS + 2] = e3 + p3
        hist[e, H_EPS + 3] += pg
        wp = t11 * p1 + t22 * p2 + t33 * p3 + t12 * pg
        wv = kd * (p1 * p1 + p2 * p2 + p3 * p3 + pg * pg)
        flowed = True
    if lnj < mtab[k, LNJ_F] or ps0 != 0.0:
        ps = compaction_pressure(mtab[k, E], mcon[k, IJF], lnj)
        hist[e, H_PS] = ps
        t11 -= ps
        t22 -= ps
        t33 -= ps
    return t11, t22, t33, t12, wp, wv, flowed


def crush_strain(row) -> float:
    """The uniaxial strain of a crushed element of this material, for the critical dt (the
    registry's ``CRUSHES`` interface): ε_D + 0.05 (at most 0.95), ε_D nominal."""
    return min(0.95, 1.0 - math.exp(-float(row[EPS_D])) + 0.05)
